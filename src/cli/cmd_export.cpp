// rodperc export: one task's bed and rods as VTK XML PolyData (.vtp) with a ParaView time
// series (.pvd). What is exact and what is reconstructed is printed, written to README.txt in
// the output folder and documented in docs/index.md ("Looking at a task").
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "dem/percolation_run.hpp"
#include "store/store.hpp"

namespace rodperc::cli {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string g6(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", x);
  return b;
}

int resolve_task(const store::StoreInfo& info, const Args& a, const std::string& path) {
  const int n = static_cast<int>(info.tasks.size());
  if (!a.has("--task")) {
    if (n == 1) return 0;
    throw InputError("export: " + path + " holds " + std::to_string(n) +
                     " tasks: pass --task ID (a task id or a row of the task table; rodperc summary " + path +
                     " lists them)");
  }
  const std::string id = a.str("--task");
  const int by_id = info.task_row(id);
  if (by_id >= 0) return by_id;
  bool digits = !id.empty();
  for (char c : id) digits = digits && c >= '0' && c <= '9';
  if (digits && id.size() < 10) {
    const int row = std::stoi(id);
    if (row < n) return row;
    throw InputError("export: --task " + id + ": row out of range (the store has rows 0.." + std::to_string(n - 1) + ")");
  }
  throw InputError("export: --task " + id + ": no task with this id in " + path + " (nor a row number)");
}

// One PolyData file: points with point arrays, cells (verts or polylines) with cell arrays.
struct PolyFile {
  std::vector<double> xyz;
  std::vector<std::pair<std::string, std::vector<double>>> point_data;
  std::vector<std::pair<std::string, std::vector<double>>> cell_data;
  std::vector<std::int64_t> connectivity, offsets;
  bool lines = false;  // cells are polylines (else vertices)
  double time = NAN;
};

void write_array(std::ofstream& os, const std::string& name, const std::vector<double>& v, const char* type,
                 int components = 1) {
  os << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
  if (components > 1) os << " NumberOfComponents=\"" << components << "\"";
  os << " format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < v.size(); ++i) os << g6(v[i]) << ((i + 1) % 12 == 0 ? "\n          " : " ");
  os << "\n        </DataArray>\n";
}

void write_ints(std::ofstream& os, const std::string& name, const std::vector<std::int64_t>& v) {
  os << "        <DataArray type=\"Int64\" Name=\"" << name << "\" format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < v.size(); ++i) os << v[i] << ((i + 1) % 20 == 0 ? "\n          " : " ");
  os << "\n        </DataArray>\n";
}

void write_vtp(const std::filesystem::path& file, const PolyFile& p) {
  std::ofstream os(file);
  if (!os) throw RuntimeFailure("export: cannot write " + file.string());
  const std::size_t np = p.xyz.size() / 3, nc = p.offsets.size();
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
        "header_type=\"UInt64\">\n  <PolyData>\n";
  if (std::isfinite(p.time)) {
    os << "    <FieldData>\n";
    write_array(os, "TimeValue", {p.time}, "Float64");
    os << "    </FieldData>\n";
  }
  os << "    <Piece NumberOfPoints=\"" << np << "\" NumberOfVerts=\"" << (p.lines ? 0 : nc) << "\" NumberOfLines=\""
     << (p.lines ? nc : 0) << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  os << "      <Points>\n";
  write_array(os, "Points", p.xyz, "Float64", 3);
  os << "      </Points>\n      <PointData>\n";
  for (const auto& [n, v] : p.point_data) write_array(os, n, v, "Float64");
  os << "      </PointData>\n      <CellData>\n";
  for (const auto& [n, v] : p.cell_data) write_array(os, n, v, "Float64");
  os << "      </CellData>\n";
  os << "      <" << (p.lines ? "Lines" : "Verts") << ">\n";
  write_ints(os, "connectivity", p.connectivity);
  write_ints(os, "offsets", p.offsets);
  os << "      </" << (p.lines ? "Lines" : "Verts") << ">\n";
  os << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  if (!os) throw RuntimeFailure("export: error writing " + file.string());
}

const char* kReadme =
    "rodperc export: one task of a store as VTK XML PolyData, lengths in d_L, times in T = sqrt(d_L/g).\n"
    "\n"
    "bed.vtp            the bed spheres: points at the centres, point array 'diameter' [d_L]; one vertex\n"
    "                   per sphere (ParaView: Point Gaussian or Glyph 'Sphere' scaled by diameter).\n"
    "rods_NNNNN.vtp     the rods at sample NNNNN (t = NNNNN * sample interval): every constituent sphere\n"
    "                   is a point (point arrays 'diameter' [d_L], 'rod'); each rod is one polyline cell\n"
    "                   through its constituents (a vertex for n = 1), cell arrays: rod, trapped (1 from\n"
    "                   its trap time on), z [d_L], theta [deg], vz [V], psi [deg], psi_exact, xy_exact.\n"
    "                   Field data TimeValue [T].\n"
    "task.pvd           the bed (part 0) and the rods (part 1) at every exported time: open this one.\n"
    "rods.pvd           the rods alone.\n"
    "\n"
    "Exact and reconstructed. The store keeps, per rod and sample, only the height z of the centre\n"
    "(unwrapped), the polar angle theta of the axis (folded to [0, 90]; a rod and its flip are the same\n"
    "body) and v_z, plus the azimuth psi at the trap. At t = 0 the whole state is exact (recomputed with\n"
    "rodperc::initial_rod_state from the seed). Afterwards z and theta are exact; the centre's x and y\n"
    "are those of t = 0 (xy_exact = 0: the lateral drift through the bed is not stored) and psi is the\n"
    "initial azimuth until the rod traps, then the stored azimuth at trap (psi_exact = 1 from the trap\n"
    "on). The constituent spheres follow from (x, y, z, theta, psi) and the rod geometry. z is unwrapped\n"
    "(a rod that passed through the periodic bed is below z = -Lz) unless --wrap-z was given.\n";

}  // namespace

int cmd_export(const std::vector<std::string>& argv) {
  Args a("export", "rodperc export FILE [--task ID] --vtk DIR [--every K | --frames N] [--wrap-z]",
         "Writes one task's bed and rods at the sampled times as VTK XML PolyData (.vtp) and a\n"
         "ParaView collection (DIR/task.pvd, a time series). Only z, theta and v_z are stored per\n"
         "sample: x, y and the azimuth are reconstructed (see DIR/README.txt and docs/index.md).");
  a.positional("FILE", "store written by rodperc run or rodperc sweep")
      .option("--task", "ID", "task id or row of the task table (not needed for a single-task store)")
      .option("--vtk", "DIR", "output folder (created)")
      .option("--every", "K", "export every K-th sample")
      .option("--frames", "N", "at most N evenly spaced samples (default 201; ignored with --every)")
      .option("--t-max", "T", "last time exported [T]")
      .flag("--wrap-z", "fold the rods' heights into the bed's periodic box [-Lz, 0)");
  if (!a.parse(argv)) return 0;
  const std::string path = a.str("FILE");
  if (!a.has("--vtk")) a.fail("--vtk DIR is required");
  a.forbid_together("--every", "--frames");
  store::StoreReader rd(path);
  const store::StoreInfo& info = rd.info();
  const int row = resolve_task(info, a, path);
  const store::TaskLayout& lay = info.tasks[static_cast<std::size_t>(row)];
  const store::TaskStatus st = rd.verify_task(row);
  if (st.state != store::TaskState::Done && st.state != store::TaskState::Failed)
    throw InputError("export: task " + lay.id + " (row " + std::to_string(row) + ") is " + store::to_string(st.state) +
                     ": nothing to export");
  const TaskResult res = rd.read_task(row);
  if (res.rods.empty()) throw InputError("export: task " + lay.id + " has no rod results (failed before any rod)");
  const Bed bed = rd.read_bed(lay.bed_index);
  const RodGeometry geom = task_geometry(lay.input);
  const int ns = res.n_samples;
  const double iv = lay.sample_interval_T;
  int every = 1;
  if (a.has("--every")) {
    every = static_cast<int>(a.integer("--every", 1, 1000000000));
  } else {
    const long long frames = a.integer("--frames", 201, 1, 1000000000);
    every = frames <= 1 ? std::max(1, ns) : std::max(1, static_cast<int>(std::ceil((ns - 1) / double(frames - 1))));
  }
  const double t_max = a.number("--t-max", INFINITY);
  const bool wrap = a.has("--wrap-z");

  const std::filesystem::path dir = a.str("--vtk");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw RuntimeFailure("export: cannot create " + dir.string() + ": " + ec.message());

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
    write_vtp(dir / "bed.vtp", b);
  }
  const std::size_t nr = res.rods.size();
  std::vector<RodState> init(nr);
  for (std::size_t i = 0; i < nr; ++i)
    init[i] = initial_rod_state(bed.box, geom, lay.input.seed, static_cast<std::int64_t>(i), lay.input.run.drop_gap_d_L);
  const int nc = geom.n;
  std::vector<std::pair<double, std::string>> frames;
  for (int j = 0; j < ns; j += every) {
    const double t = j * iv;
    if (t > t_max + 1e-12) break;
    PolyFile p;
    p.time = t;
    p.lines = nc > 1;
    std::vector<double> dia, rod_pt, c_rod, c_trap, c_z, c_th, c_vz, c_psi, c_psi_exact, c_xy_exact;
    for (std::size_t i = 0; i < nr; ++i) {
      const RodResult& rr = res.rods[i];
      const std::size_t at = i * static_cast<std::size_t>(ns) + static_cast<std::size_t>(j);
      double z = res.traj_z_d_L[at], th = res.traj_theta_deg[at];
      const double vz = res.traj_vz_V[at];
      const bool trapped_now = rr.trapped && rr.trap_time_T >= 0 && t >= rr.trap_time_T - 1e-12;
      double u[3];
      double psi;
      bool psi_exact = false;
      if (j == 0) {
        for (int c = 0; c < 3; ++c) u[c] = init[i].u[c];
        z = init[i].r[2];
        psi = std::atan2(u[1], u[0]) / kDeg;
        th = std::acos(std::fmin(1.0, std::fabs(u[2]))) / kDeg;
        psi_exact = true;
      } else {
        const double sgn = init[i].u[2] < 0 ? -1.0 : 1.0;
        psi = trapped_now ? rr.psi_trap_deg : std::atan2(sgn * init[i].u[1], sgn * init[i].u[0]) / kDeg;
        psi_exact = trapped_now;
        u[0] = std::sin(th * kDeg) * std::cos(psi * kDeg);
        u[1] = std::sin(th * kDeg) * std::sin(psi * kDeg);
        u[2] = std::cos(th * kDeg);
      }
      const double zc = wrap ? bed.box.wrap_z(z) : z;
      const std::int64_t first = static_cast<std::int64_t>(p.xyz.size() / 3);
      for (int k = 0; k < nc; ++k) {
        const double s = geom.offsets_d_L[static_cast<std::size_t>(k)];
        p.xyz.insert(p.xyz.end(), {init[i].r[0] + s * u[0], init[i].r[1] + s * u[1], zc + s * u[2]});
        dia.push_back(geom.d_S_d_L);
        rod_pt.push_back(static_cast<double>(i));
        p.connectivity.push_back(first + k);
      }
      p.offsets.push_back(first + nc);
      c_rod.push_back(static_cast<double>(i));
      c_trap.push_back(trapped_now ? 1 : 0);
      c_z.push_back(z);
      c_th.push_back(th);
      c_vz.push_back(vz);
      c_psi.push_back(psi);
      c_psi_exact.push_back(psi_exact ? 1 : 0);
      c_xy_exact.push_back(j == 0 ? 1 : 0);
    }
    p.point_data = {{"diameter", dia}, {"rod", rod_pt}};
    p.cell_data = {{"rod", c_rod},   {"trapped", c_trap}, {"z", c_z},
                   {"theta", c_th},  {"vz", c_vz},        {"psi", c_psi},
                   {"psi_exact", c_psi_exact}, {"xy_exact", c_xy_exact}};
    char name[32];
    std::snprintf(name, sizeof name, "rods_%05d.vtp", j);
    write_vtp(dir / name, p);
    frames.emplace_back(t, name);
  }
  for (const char* pvd : {"task.pvd", "rods.pvd"}) {
    std::ofstream os(dir / pvd);
    if (!os) throw RuntimeFailure("export: cannot write " + (dir / pvd).string());
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          "  <Collection>\n";
    const bool with_bed = std::string(pvd) == "task.pvd";
    for (const auto& [t, f] : frames) {
      if (with_bed) os << "    <DataSet timestep=\"" << g6(t) << "\" group=\"\" part=\"0\" file=\"bed.vtp\"/>\n";
      os << "    <DataSet timestep=\"" << g6(t) << "\" group=\"\" part=\"" << (with_bed ? 1 : 0) << "\" file=\"" << f
         << "\"/>\n";
    }
    os << "  </Collection>\n</VTKFile>\n";
  }
  {
    std::ofstream os(dir / "README.txt");
    os << kReadme << "\nstore: " << path << "\ntask: " << lay.id << " (row " << row << "), R = " << geom.size_ratio
       << ", L* = " << geom.Lstar << ", A = " << geom.A << ", n = " << geom.n << ", seed = " << lay.input.seed
       << ", rods = " << nr << ", bed " << bed.id << " (" << bed.size() << " spheres, box " << bed.box.Lx_d_L << " x "
       << bed.box.Ly_d_L << " x " << bed.box.Lz_d_L << " d_L)\nframes: " << frames.size() << ", every " << every
       << " samples (" << every * iv << " T)\n";
  }
  std::printf("export: %s task %s (row %d): bed of %zu spheres, %zu rods x %d constituents, %zu frames (every %d "
              "samples, %.4g T) in %s; open %s/task.pvd in ParaView. Exact: z, theta, v_z per sample, the whole "
              "state at t = 0 and psi from the trap on; reconstructed: x, y (from t = 0) and psi before the trap "
              "(see %s/README.txt)\n",
              path.c_str(), lay.id.c_str(), row, bed.size(), nr, nc, frames.size(), every, every * iv,
              dir.string().c_str(), dir.string().c_str(), dir.string().c_str());
  return 0;
}

}  // namespace rodperc::cli
