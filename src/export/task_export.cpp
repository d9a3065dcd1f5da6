#include "export/task_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/output_file.hpp"
#include "dem/percolation_run.hpp"
#include "export/vtk_writer.hpp"
#include "store/store.hpp"

namespace rodperc::vtk {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string frame_name(int sample) {
  char name[32];
  std::snprintf(name, sizeof name, "rods_%05d.vtp", sample);
  return name;
}

int resolve_task(const store::StoreInfo& info, const std::string& id, const std::string& path) {
  const int n = static_cast<int>(info.tasks.size());
  if (id.empty()) {
    if (n == 1) return 0;
    throw InputError(
        "export: " + path + " holds " + std::to_string(n) +
        " tasks: pass --task ID (a task id or a row of the task table; rodperc summary " + path +
        " lists them)");
  }
  const int by_id = info.task_row(id);
  if (by_id >= 0) return by_id;
  bool digits = !id.empty();
  for (char c : id) digits = digits && c >= '0' && c <= '9';
  if (digits && id.size() < 10) {
    const int row = std::stoi(id);
    if (row < n) return row;
    throw InputError("export: --task " + id + ": row out of range (the store has rows 0.." +
                     std::to_string(n - 1) + ")");
  }
  throw InputError("export: --task " + id + ": no task with this id in " + path +
                   " (nor a row number)");
}

// Every file of an export goes through the output gate: an existing one is replaced only with
// --force, never a link or an HDF5 file (so a link planted in DIR cannot carry the export onto
// a store), never the store read. check() runs every name's rules before the first is written.
struct ExportFiles {
  std::filesystem::path dir;
  bool force = false;
  std::string store;
  OutputRequest request(const std::string& name) const {
    return OutputRequest{(dir / name).string(), "export", "--vtk", force, {store}, {}};
  }
  void check(const std::vector<std::string>& names) const {
    for (const std::string& n : names) OutputFile probe(request(n));
  }
  void write(const std::string& name, const std::string& text) const {
    write_output_text(request(name), text);
  }
};

const char* kReadme =
    "rodperc export: one task of a store as VTK XML PolyData, lengths in d_L, times in T = "
    "sqrt(d_L/g).\n"
    "\n"
    "bed.vtp            the bed spheres: points at the centres, point array 'diameter' [d_L]; one "
    "vertex\n"
    "                   per sphere (ParaView: Point Gaussian or Glyph 'Sphere' scaled by "
    "diameter).\n"
    "rods_NNNNN.vtp     the rods at sample NNNNN (t = NNNNN * sample interval): every constituent "
    "sphere\n"
    "                   is a point (point arrays 'diameter' [d_L], 'rod', 'exact'); each rod is "
    "one polyline\n"
    "                   cell through its constituents (a vertex for n = 1), cell arrays: rod, "
    "exact,\n"
    "                   trapped (1 from its trap time on), x, y, z [d_L], theta [deg], vz [V], psi "
    "[deg],\n"
    "                   psi_exact, xy_exact. Field data TimeValue [T], traced_rods.\n"
    "task.pvd           the bed (part 0) and the rods (part 1) at every exported time: open this "
    "one.\n"
    "rods.pvd           the rods alone.\n"
    "\n"
    "Exact and reconstructed. Traced rods (the first trace_rods rods of the task: rodperc run "
    "traces\n"
    "all by default, campaigns none unless the sweep sets run.trace_rods) have their whole state "
    "stored\n"
    "at every sample (/trace: unwrapped x, y and the axis u, besides z): they are drawn exactly, "
    "exact = 1\n"
    "(f32 positions, ~1e-6 d_L). Other rods (exact = 0) keep the approximation: the store has per "
    "sample\n"
    "only z (unwrapped), theta (folded to [0, 90]) and v_z, plus the azimuth psi at the trap. At t "
    "= 0\n"
    "their whole state is exact (recomputed with rodperc::initial_rod_state from the seed); "
    "afterwards z\n"
    "and theta are exact, x and y are those of t = 0 (xy_exact = 0) and psi is the initial azimuth "
    "until\n"
    "the rod traps, then the stored azimuth at trap (psi_exact = 1 from the trap on); such rods "
    "may be\n"
    "drawn passing through bed spheres. The constituent spheres follow from (x, y, z, axis) and "
    "the rod\n"
    "geometry. x, y and z are unwrapped (a rod that drifted or passed through the periodic bed is "
    "outside\n"
    "its box) unless --wrap-xy / --wrap-z fold the centre into the box.\n";

}  // namespace

ExportReport export_task(const ExportRequest& req) {
  const std::string& path = req.store_path;
  store::StoreReader rd(path);
  const store::StoreInfo& info = rd.info();
  const int row = resolve_task(info, req.task, path);
  const store::TaskLayout& lay = info.tasks[static_cast<std::size_t>(row)];
  const store::TaskStatus st = rd.verify_task(row);
  if (st.state != store::TaskState::Done && st.state != store::TaskState::Failed)
    throw InputError("export: task " + lay.id + " (row " + std::to_string(row) + ") is " +
                     store::to_string(st.state) + ": nothing to export");
  const TaskResult res = rd.read_task(row);
  if (res.rods.empty())
    throw InputError("export: task " + lay.id + " has no rod results (failed before any rod)");
  const Bed bed = rd.read_bed(lay.bed_index);
  const RodGeometry geom = task_geometry(lay.input);
  const int ns = res.n_samples;
  const double iv = lay.sample_interval_T;
  const double t_max = req.t_max_T;
  // The samples exported: every K-th, or exactly N evenly spaced from the first to the last
  // sample up to t_max (all of them when there are fewer).
  int last = ns - 1;
  while (last > 0 && last * iv > t_max + 1e-12) --last;
  std::vector<int> samples;
  if (req.every > 0) {
    const int every = req.every;
    for (int j = 0; j <= last; j += every) samples.push_back(j);
  } else {
    const long long want = req.frames;
    if (want >= last + 1) {
      for (int j = 0; j <= last; ++j) samples.push_back(j);
    } else if (want == 1) {
      samples.push_back(0);
    } else {
      for (long long k = 0; k < want; ++k)
        samples.push_back(static_cast<int>(
            std::llround(static_cast<double>(k) * last / static_cast<double>(want - 1))));
    }
  }
  const double every =
      samples.size() > 1 ? samples.back() / static_cast<double>(samples.size() - 1) : 1.0;
  const bool wrap = req.wrap_z;
  const bool wrap_xy = req.wrap_xy;

  const std::filesystem::path dir = req.dir;
  std::error_code ec;
  {
    std::error_code lec;
    if (std::filesystem::is_symlink(dir, lec))
      throw InputError("export: --vtk '" + dir.string() +
                       "' is a symbolic link: rodperc never writes through one (give the real "
                       "folder)");
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw RuntimeFailure("export: cannot create " + dir.string() + ": " + ec.message());
  const ExportFiles out{dir, req.force, path};
  {
    std::vector<std::string> names{"bed.vtp", "task.pvd", "rods.pvd", "README.txt"};
    for (int j : samples) names.push_back(frame_name(j));
    out.check(names);
  }

  {
    PolyFile b;
    std::vector<double> d(bed.size()), rad(bed.size());
    for (std::size_t i = 0; i < bed.size(); ++i) {
      b.xyz.insert(b.xyz.end(), {bed.x[i], bed.y[i], bed.z[i]});
      d[i] = bed.d[i];
      rad[i] = 0.5 * bed.d[i];
      b.connectivity.push_back(static_cast<std::int64_t>(i));
      b.offsets.push_back(static_cast<std::int64_t>(i + 1));
    }
    b.point_data = {{"diameter", d}, {"radius", rad}};
    out.write("bed.vtp", vtp_text(b));
  }
  const std::size_t nr = res.rods.size();
  std::vector<RodState> init(nr);
  for (std::size_t i = 0; i < nr; ++i)
    init[i] = initial_rod_state(bed.box, geom, lay.input.seed, static_cast<std::int64_t>(i),
                                lay.input.run.drop_gap_d_L);
  const int nc = geom.n;
  const std::size_t n_exact = std::min(nr, static_cast<std::size_t>(res.n_trace));
  const std::string exact_note =
      n_exact == nr
          ? "all " + std::to_string(nr) + " rods exact (traced: x, y, z and axis stored per sample)"
      : n_exact == 0 ? "no rod traced: rods 0.." + std::to_string(nr - 1) +
                           " approximate after t = 0 (x, y of t = 0, azimuth reconstructed; cell "
                           "array exact = 0)"
                     : "rods 0.." + std::to_string(n_exact - 1) + " exact (traced); rods " +
                           std::to_string(n_exact) + ".." + std::to_string(nr - 1) +
                           " approximate after t = 0 (not traced: x, y of t = 0, azimuth "
                           "reconstructed; exact = 0)";
  std::vector<Frame> frames;
  for (int j : samples) {
    const double t = j * iv;
    PolyFile p;
    p.time = t;
    p.lines = nc > 1;
    p.comment = exact_note;
    std::vector<double> dia, rod_pt, pt_exact, c_rod, c_exact, c_trap, c_x, c_y, c_z, c_th, c_vz,
        c_psi, c_psi_exact, c_xy_exact;
    for (std::size_t i = 0; i < nr; ++i) {
      const RodResult& rr = res.rods[i];
      const std::size_t at = i * static_cast<std::size_t>(ns) + static_cast<std::size_t>(j);
      double z = res.traj_z_d_L[at], th = res.traj_theta_deg[at];
      const double vz = res.traj_vz_V[at];
      const bool trapped_now = rr.trapped && rr.trap_time_T >= 0 && t >= rr.trap_time_T - 1e-12;
      double u[3];
      double psi;
      bool psi_exact = false;
      const bool traced = i < n_exact;
      double x = init[i].r[0], y = init[i].r[1];
      if (traced) {
        // The stored state (f32): the centre and the unfolded axis.
        const std::size_t tr = i * static_cast<std::size_t>(ns) + static_cast<std::size_t>(j);
        x = res.trace_x_d_L[tr];
        y = res.trace_y_d_L[tr];
        u[0] = res.trace_ux[tr];
        u[1] = res.trace_uy[tr];
        u[2] = res.trace_uz[tr];
        const double norm =
            std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);  // 1 to f32 rounding
        for (double& c : u) c /= norm;
        const double sgn = u[2] < 0 ? -1.0 : 1.0;
        psi = std::atan2(sgn * u[1], sgn * u[0]) / kDeg;
        psi_exact = true;
      } else if (j == 0) {
        for (int c = 0; c < 3; ++c) u[c] = init[i].u[c];
        z = init[i].r[2];
        psi = std::atan2(u[1], u[0]) / kDeg;
        th = std::acos(std::fmin(1.0, std::fabs(u[2]))) / kDeg;
        psi_exact = true;
      } else {
        const double sgn = init[i].u[2] < 0 ? -1.0 : 1.0;
        psi = trapped_now ? rr.psi_trap_deg
                          : std::atan2(sgn * init[i].u[1], sgn * init[i].u[0]) / kDeg;
        psi_exact = trapped_now;
        u[0] = std::sin(th * kDeg) * std::cos(psi * kDeg);
        u[1] = std::sin(th * kDeg) * std::sin(psi * kDeg);
        u[2] = std::cos(th * kDeg);
      }
      const double zc = wrap ? bed.box.wrap_z(z) : z;
      const double xc = wrap_xy ? bed.box.wrap_x(x) : x, yc = wrap_xy ? bed.box.wrap_y(y) : y;
      const bool exact = traced || j == 0;
      const std::int64_t first = static_cast<std::int64_t>(p.xyz.size() / 3);
      for (int k = 0; k < nc; ++k) {
        const double s = geom.offsets_d_L[static_cast<std::size_t>(k)];
        p.xyz.insert(p.xyz.end(), {xc + s * u[0], yc + s * u[1], zc + s * u[2]});
        dia.push_back(geom.d_S_d_L);
        rod_pt.push_back(static_cast<double>(i));
        pt_exact.push_back(exact ? 1 : 0);
        p.connectivity.push_back(first + k);
      }
      p.offsets.push_back(first + nc);
      c_rod.push_back(static_cast<double>(i));
      c_exact.push_back(exact ? 1 : 0);
      c_x.push_back(x);
      c_y.push_back(y);
      c_trap.push_back(trapped_now ? 1 : 0);
      c_z.push_back(z);
      c_th.push_back(th);
      c_vz.push_back(vz);
      c_psi.push_back(psi);
      c_psi_exact.push_back(psi_exact ? 1 : 0);
      c_xy_exact.push_back(exact ? 1 : 0);
    }
    p.point_data = {{"diameter", dia}, {"rod", rod_pt}, {"exact", pt_exact}};
    p.cell_data = {{"rod", c_rod},
                   {"exact", c_exact},
                   {"trapped", c_trap},
                   {"x", c_x},
                   {"y", c_y},
                   {"z", c_z},
                   {"theta", c_th},
                   {"vz", c_vz},
                   {"psi", c_psi},
                   {"psi_exact", c_psi_exact},
                   {"xy_exact", c_xy_exact}};
    p.traced_rods = static_cast<double>(n_exact);
    const std::string name = frame_name(j);
    out.write(name, vtp_text(p));
    frames.push_back({t, name});
  }
  out.write("task.pvd", pvd_text(frames, "bed.vtp"));
  out.write("rods.pvd", pvd_text(frames));
  {
    std::ostringstream os;
    os << kReadme << "\nstore: " << path << "\ntask: " << lay.id << " (row " << row
       << "), R = " << geom.size_ratio << ", L* = " << geom.Lstar << ", A = " << geom.A
       << ", n = " << geom.n << ", seed = " << lay.input.seed << ", rods = " << nr << ", bed "
       << bed.id << " (" << bed.size() << " spheres, box " << bed.box.Lx_d_L << " x "
       << bed.box.Ly_d_L << " x " << bed.box.Lz_d_L << " d_L)\nframes: " << frames.size()
       << ", every " << every << " samples on average (" << every * iv << " T)\n"
       << exact_note << "\n";
    out.write("README.txt", os.str());
  }
  ExportReport r;
  r.task_id = lay.id;
  r.row = row;
  r.bed_spheres = bed.size();
  r.rods = nr;
  r.constituents = nc;
  r.frames = frames.size();
  r.every = every;
  r.every_T = every * iv;
  r.exact_note = exact_note;
  r.all_exact = n_exact == nr;
  return r;
}

}  // namespace rodperc::vtk
