// Driver of the LAMMPS peer harness (bench/peers/lammps/run.sh): one rodperc case against the
// same case in LAMMPS, from the same percolating state.
//
//   bench_peer_lammps prepare --Lstar 0.43 --n 5 [--R 7] [--rods 1000] [--equil-steps 40000]
//                             [--bed-cache DIR] [--mu MU] --out DIR
//     Builds (or loads from DIR/bed-<bed_protocol_id>.bin, writing it there when missing) the
//     default bed make_bed_for_seed(1, 3000, Material{}); places the rods inside the bed without
//     overlaps, at rest, exactly as bench_dem does; integrates them with rodperc for --equil-steps
//     steps (the equilibration: the rods leave the at-rest start and percolate), each rod then a
//     few steps more until it is not in the middle of a collision; writes the resulting state
//     (DIR/state.bin, exact doubles) and the equivalent LAMMPS input: DIR/data.lmp (atoms,
//     velocities, molecule IDs), DIR/rigid.txt (fix rigid/small infile: uniform-cylinder mass
//     and inertia, centre-of-mass velocity, angular momentum, image flags), DIR/in.lmp and
//     DIR/info.txt (scales and parameters, key = value).
//     --mu MU > 0: the LAMMPS input has friction (docs/physics.md 3.1: pair gran/hooke/history
//     with the same k_t, gamma_t, mu; the full inertia in the infile); the equilibration stays
//     frictionless, so the state is the frictionless case's.
//     --contact hertz: both codes use the Hertz law (docs/physics.md 3.2; LAMMPS pair
//     gran/hertz/history with Kn = k_n / sqrt(alpha_ref R_ref), the dampings over M
//     sqrt(alpha_ref R_ref)), the equilibration included (the state is the Hertz case's).
//
//   bench_peer_lammps run --state DIR/state.bin --steps N --sample S [--rods K] [--repeat R]
//                         [--traj PREFIX] [--mu MU] [--contact hooke|hertz]
//                         [--dem-path simd|scalar]
//     Runs run_task from that state (rods never frozen, so every rod-step is work, as in
//     LAMMPS) for N steps, sampling every S steps; prints
//       rodperc_ns_per_rod_step <wall> rodperc_cpu_ns_per_rod_step <cpu> rod_steps <n> wall_s <s>
//     and, with --traj, writes PREFIX_vz.txt and PREFIX_z.txt (one row per rod, samples 0..N/S,
//     units V and d_L). --rods K runs only the first K rods (the instruction count uses this);
//     --repeat R runs it R times back to back and reports the median; --dem-path: run_task's
//     path (default simd, as campaigns; the results are bitwise the same).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bed/bed_protocol.hpp"
#include "core/random.hpp"
#include "dem/bed_image_grid.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_integrator.hpp"
#include "rods_inside_bed.hpp"

using namespace rodperc;

namespace {

struct Args {
  std::vector<std::string> a;
  std::string get(const std::string& key, const std::string& def = "") const {
    for (std::size_t i = 0; i + 1 < a.size(); ++i)
      if (a[i] == key) return a[i + 1];
    return def;
  }
  bool has(const std::string& key) const {
    for (const auto& s : a)
      if (s == key) return true;
    return false;
  }
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "bench_peer_lammps: %s\n", msg.c_str());
  std::exit(2);
}

using rodperc::bench::inside_bed;

// ---- binary files: raw little-endian doubles (the harness runs on one machine) ----
constexpr char kBedMagic[8] = {'R', 'P', 'B', 'E', 'D', '0', '1', '\0'};
constexpr char kStateMagic[8] = {'R', 'P', 'S', 'T', 'A', '0', '1', '\0'};

template <class T>
void put(std::ofstream& f, const T& v) {
  f.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::ifstream& f, T& v) {
  f.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!f) throw std::runtime_error("truncated file");
}

void write_bed(const Bed& bed, std::ofstream& f) {
  f.write(kBedMagic, 8);
  put(f, static_cast<std::int64_t>(bed.size()));
  put(f, bed.box.Lx_d_L);
  put(f, bed.box.Ly_d_L);
  put(f, bed.box.Lz_d_L);
  for (const std::vector<double>* v : {&bed.x, &bed.y, &bed.z, &bed.d})
    for (double x : *v) put(f, x);
}

Bed read_bed(std::ifstream& f, const std::string& id) {
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, kBedMagic, 8) != 0) throw std::runtime_error("not a bed file");
  std::int64_t n = 0;
  get(f, n);
  Bed bed;
  get(f, bed.box.Lx_d_L);
  get(f, bed.box.Ly_d_L);
  get(f, bed.box.Lz_d_L);
  for (std::vector<double>* v : {&bed.x, &bed.y, &bed.z, &bed.d}) {
    v->resize(static_cast<std::size_t>(n));
    for (double& x : *v) get(f, x);
  }
  bed.id = id;
  bed.origin = "import:peer";
  return bed;
}

// The bed cache is keyed by bed_protocol_id, which changes with the protocol and the algorithm
// version: a stale file is never read.
Bed load_or_build_bed(const std::string& cache_dir) {
  BedProtocol p;
  p.seed = 1;
  p.n_bed = 3000;
  const std::string path =
      cache_dir.empty() ? "" : cache_dir + "/bed-" + bed_protocol_id(p, Material{}) + ".bin";
  if (!path.empty() && std::filesystem::exists(path)) {
    std::ifstream f(path, std::ios::binary);
    return read_bed(f, "peer-bed");
  }
  const auto t0 = std::chrono::steady_clock::now();
  Bed bed = make_bed_for_seed(1, 3000, Material{});
  std::fprintf(stderr, "built bed make_bed_for_seed(1, 3000) in %.1f s, phi = %.4f\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
               bed.packing_fraction());
  if (!path.empty()) {
    std::filesystem::create_directories(cache_dir);
    const std::string tmp = path + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary);
      write_bed(bed, f);
    }
    std::filesystem::rename(tmp, path);
  }
  return bed;
}

struct Case {
  double R = 7, Lstar = 0.43;
  int n = 5;
  double mu = 0;                               // friction: from --mu, not stored in the state file
  ContactModel contact = ContactModel::Hooke;  // from --contact, likewise
};

ContactModel contact_option(const std::string& v) {
  if (v != "hooke" && v != "hertz") die("--contact must be hooke or hertz");
  return v == "hertz" ? ContactModel::Hertz : ContactModel::Hooke;
}

TaskInput task_input(const Case& c, int rods) {
  TaskInput in;
  in.size_ratio = c.R;
  in.A = c.Lstar * c.R;
  in.n = c.n;
  in.run.n_rods = rods;
  in.run.confirm_window_T = 1e9;  // never freeze: every rod-step is work, as in LAMMPS
  in.run.mu = c.mu;
  in.run.contact = c.contact;
  return in;
}

std::string g17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// ---- LAMMPS input (CGS) ----
void write_lammps(const std::string& dir, const Bed& bed, const RodGeometry& g, const Material& mat,
                  const std::vector<RodState>& rods, double skin_d_L, const RunParams& run) {
  const double dL = mat.d_L_cm, T = mat.T_s(), V = mat.V_cm_s();
  const double Lx = bed.box.Lx_d_L * dL, Ly = bed.box.Ly_d_L * dL, Lz = bed.box.Lz_d_L * dL;
  const double d_S = g.d_S_d_L * dL;
  const double M = g.M_g, Ip = g.I_perp_g_cm2;
  const double I_ax = g.I_par_g_cm2;  // M d_S^2 / 8 of the cylinder (excited with friction only)
  const double m_atom = M / g.n;      // constituent masses sum to M: gravity per atom = M g
  const double rho_atom = m_atom / (std::numbers::pi * d_S * d_S * d_S / 6.0);
  const std::size_t nb = bed.size();
  const std::size_t natoms = nb + rods.size() * static_cast<std::size_t>(g.n);

  auto image = [](double x, double lo, double L, double& wrapped) {
    const double k = std::floor((x - lo) / L);
    wrapped = x - k * L;
    if (wrapped >= lo + L) {
      wrapped -= L;
      return static_cast<long>(k) + 1;
    }
    if (wrapped < lo) {
      wrapped += L;
      return static_cast<long>(k) - 1;
    }
    return static_cast<long>(k);
  };

  {
    std::ofstream f(dir + "/data.lmp");
    f << "LAMMPS data file: rodperc peer, R = " << g.size_ratio << ", L* = " << g.Lstar
      << ", n = " << g.n << ", " << rods.size() << " rods, bed of " << nb << " (cgs)\n\n";
    f << natoms << " atoms\n2 atom types\n\n";
    f << "0 " << g17(Lx) << " xlo xhi\n0 " << g17(Ly) << " ylo yhi\n"
      << g17(-Lz) << " 0 zlo zhi\n\n";
    f << "Atoms # sphere\n\n";
    long id = 1;
    for (std::size_t j = 0; j < nb; ++j, ++id) {
      double x, y, z;
      const long ix = image(bed.x[j] * dL, 0, Lx, x), iy = image(bed.y[j] * dL, 0, Ly, y),
                 iz = image(bed.z[j] * dL, -Lz, Lz, z);
      f << id << " 1 " << g17(bed.d[j] * dL) << " " << g17(mat.rho_g_cm3) << " " << g17(x) << " "
        << g17(y) << " " << g17(z) << " " << ix << " " << iy << " " << iz << "\n";
    }
    for (const RodState& s : rods)
      for (int k = 0; k < g.n; ++k, ++id) {
        const double off = g.offsets_d_L[static_cast<std::size_t>(k)];
        double x, y, z;
        const long ix = image((s.r[0] + off * s.u[0]) * dL, 0, Lx, x);
        const long iy = image((s.r[1] + off * s.u[1]) * dL, 0, Ly, y);
        const long iz = image((s.r[2] + off * s.u[2]) * dL, -Lz, Lz, z);
        f << id << " 2 " << g17(d_S) << " " << g17(rho_atom) << " " << g17(x) << " " << g17(y)
          << " " << g17(z) << " " << ix << " " << iy << " " << iz << "\n";
      }
    f << "\nVelocities\n\n";
    id = 1;
    for (std::size_t j = 0; j < nb; ++j, ++id) f << id << " 0 0 0 0 0 0\n";
    for (const RodState& s : rods)
      for (int k = 0; k < g.n; ++k, ++id) {
        // v_k = v + omega x (s_k u), cgs; the constituents carry the body's angular velocity.
        const double off = g.offsets_d_L[static_cast<std::size_t>(k)];
        const double a[3] = {off * s.u[0], off * s.u[1], off * s.u[2]};
        const double wxa[3] = {s.w[1] * a[2] - s.w[2] * a[1], s.w[2] * a[0] - s.w[0] * a[2],
                               s.w[0] * a[1] - s.w[1] * a[0]};
        f << id;
        for (int c = 0; c < 3; ++c)
          f << " " << g17((s.v[c] + wxa[c]) * V);  // omega x a is in d_L/T = V
        for (int c = 0; c < 3; ++c) f << " " << g17(s.w[c] / T);
        f << "\n";
      }
    f << "\nMolecules\n\n";
    id = 1;
    for (std::size_t j = 0; j < nb; ++j, ++id) f << id << " 0\n";
    for (std::size_t r = 0; r < rods.size(); ++r)
      for (int k = 0; k < g.n; ++k, ++id) f << id << " " << r + 1 << "\n";
  }
  {
    // fix rigid/small infile: ID masstotal xcm ycm zcm ixx iyy izz ixy ixz iyz vxcm vycm vzcm
    // lx ly lz ixcm iycm izcm; inertia in the space frame: I_perp (1 - u u) + I_ax u u, L = I w.
    std::ofstream f(dir + "/rigid.txt");
    f << "# rodperc peer: uniform-cylinder mass and inertia of RodGeometry (cgs)\n"
      << rods.size() << "\n";
    for (std::size_t r = 0; r < rods.size(); ++r) {
      const RodState& s = rods[r];
      double x, y, z;
      const long ix = image(s.r[0] * dL, 0, Lx, x), iy = image(s.r[1] * dL, 0, Ly, y),
                 iz = image(s.r[2] * dL, -Lz, Lz, z);
      const double* u = s.u;
      auto I = [&](int a, int b) {
        return Ip * ((a == b ? 1.0 : 0.0) - u[a] * u[b]) + I_ax * u[a] * u[b];
      };
      f << r + 1 << " " << g17(M) << " " << g17(x) << " " << g17(y) << " " << g17(z) << " "
        << g17(I(0, 0)) << " " << g17(I(1, 1)) << " " << g17(I(2, 2)) << " " << g17(I(0, 1)) << " "
        << g17(I(0, 2)) << " " << g17(I(1, 2));
      for (int c = 0; c < 3; ++c) f << " " << g17(s.v[c] * V);
      // L = I omega: I_perp omega without friction (omega normal to u), + I_ax spin with it.
      for (int c = 0; c < 3; ++c)
        f << " " << g17((I(c, 0) * s.w[0] + I(c, 1) * s.w[1] + I(c, 2) * s.w[2]) / T);
      f << " " << ix << " " << iy << " " << iz << "\n";
    }
  }
  {
    const double skin = skin_d_L * dL;
    // Ghost cutoff: a body's atoms within its extent of the owning atom, plus a pair cutoff.
    const double comm_cut = 0.5 * g.l_d_L * dL + 0.5 * (dL + d_S) + skin;
    std::ofstream f(dir + "/in.lmp");
    f << "# rodperc peer: R = " << g.size_ratio << ", L* = " << g.Lstar << ", n = " << g.n << ", "
      << rods.size() << " rods in a frozen bed of " << nb << " spheres. Units cgs.\n"
      << "# Run: lmp -in in.lmp -var steps N -var sample S -var dumpfile FILE\n"
      << "units           cgs\n"
      << "atom_style      sphere\n"
      << "atom_modify     map array\n"
      << "boundary        p p p\n"
      << "newton          on\n"
      << "comm_modify     vel yes cutoff " << g17(comm_cut) << "\n"
      << "fix             prop all property/atom mol ghost yes\n"
      << "read_data       data.lmp fix prop NULL Molecules\n"
      << "group           bed type 1\n"
      << "group           rods type 2\n"
      << "# linear spring-dashpot; gran/hooke(/history) damps with meff * gamma * v and meff =\n"
      << "# the rod's body mass (bed frozen), so gamma_n / M and gamma_t / M here.\n";
    // Hertz (docs/physics.md 3.2): LAMMPS multiplies the Hooke forces by sqrt(alpha R_eff);
    // rodperc by sqrt(alpha R_eff / (alpha_ref R_ref)), so every coefficient over
    // sqrt(alpha_ref R_ref) [cm] (R_ref: a constituent against a bed sphere of d_L).
    const bool hertz = run.contact == ContactModel::Hertz;
    const double r_S = 0.5 * d_S, r_L = 0.5 * dL;
    const double c_h =
        hertz ? 1.0 / std::sqrt(g.contact.alpha_ref_cm * r_S * r_L / (r_S + r_L)) : 1.0;
    const std::string style = hertz ? "gran/hertz/history" : "gran/hooke";
    if (run.mu > 0)  // Cundall-Strack: Kt = k_t, gamma_t, xmu = mu, dampflag 1 (section 3.1)
      f << "pair_style      " << (hertz ? style : "gran/hooke/history") << " "
        << g17(c_h * mat.k_n_dyn_cm) << " " << g17(c_h * run.kt_ratio * mat.k_n_dyn_cm) << " "
        << g17(c_h * mat.gamma_n_g_s / M) << " "
        << g17(c_h * run.gammat_ratio * mat.gamma_n_g_s / M) << " " << g17(run.mu) << " 1\n";
    else  // normal only: Kt = 0, gamma_t = 0, xmu = 0
      f << "pair_style      " << style << " " << g17(c_h * mat.k_n_dyn_cm) << " 0.0 "
        << g17(c_h * mat.gamma_n_g_s / M) << " 0.0 0.0 0\n";
    f << "pair_coeff      * *\n"
      << "neighbor        " << g17(skin) << " bin\n"
      << "neigh_modify    every 1 delay 0 check yes exclude type 1 1 exclude type 2 2\n"
      << "timestep        " << g17(g.dt_s) << "\n"
      << "fix             grav rods gravity " << g17(mat.g_cm_s2) << " vector 0 0 -1\n"
      << "fix             frz bed freeze\n"
      << "fix             rig rods rigid/small molecule infile rigid.txt\n"
      << "compute         rl rods rigid/local rig mol xu yu zu vx vy vz omegax omegay omegaz\n"
      << "dump            d rods local ${sample} ${dumpfile} index c_rl[1] c_rl[2] c_rl[3] c_rl[4] "
         "c_rl[5] c_rl[6] c_rl[7] c_rl[8] c_rl[9] c_rl[10]\n"
      << "dump_modify     d format float %.10g\n"
      << "thermo_style    custom step cpu atoms\n"
      << "thermo          ${steps}\n"
      << "run             ${steps}\n";
  }
  {
    std::ofstream f(dir + "/info.txt");
    f << std::setprecision(17);
    f << "R = " << g.size_ratio << "\nLstar = " << g.Lstar << "\nn = " << g.n
      << "\nrods = " << rods.size() << "\nd_L_cm = " << dL << "\nT_s = " << T << "\nV_cm_s = " << V
      << "\ndt_s = " << g.dt_s << "\ndt_T = " << g.dt_T << "\nM_g = " << M
      << "\nI_perp_g_cm2 = " << Ip << "\nI_axial_g_cm2 = " << I_ax << "\nl_d_L = " << g.l_d_L
      << "\nd_S_d_L = " << g.d_S_d_L
      << "\nsample_steps = " << std::max<long long>(1, std::llround(0.05 / g.dt_T))
      << "\nskin_d_L = " << skin_d_L << "\ngamma_n_lammps_per_s = " << mat.gamma_n_g_s / M
      << "\nmu = " << run.mu
      << "\ncontact = " << (run.contact == ContactModel::Hertz ? "hertz" : "hooke") << "\n";
  }
}

void write_state(const std::string& path, const Bed& bed, const Case& c,
                 const std::vector<RodState>& rods) {
  std::ofstream f(path, std::ios::binary);
  f.write(kStateMagic, 8);
  put(f, c.R);
  put(f, c.Lstar);
  put(f, static_cast<std::int64_t>(c.n));
  put(f, static_cast<std::int64_t>(rods.size()));
  for (const RodState& s : rods)
    for (const double* a : {s.r, s.u, s.v, s.w})
      for (int k = 0; k < 3; ++k) put(f, a[k]);
  write_bed(bed, f);
}

void read_state(const std::string& path, Bed& bed, Case& c, std::vector<RodState>& rods) {
  std::ifstream f(path, std::ios::binary);
  char magic[8];
  f.read(magic, 8);
  if (!f || std::memcmp(magic, kStateMagic, 8) != 0) die(path + " is not a state file");
  std::int64_t n = 0, nr = 0;
  get(f, c.R);
  get(f, c.Lstar);
  get(f, n);
  get(f, nr);
  c.n = static_cast<int>(n);
  rods.resize(static_cast<std::size_t>(nr));
  for (RodState& s : rods)
    for (double* a : {s.r, s.u, s.v, s.w})
      for (int k = 0; k < 3; ++k) get(f, a[k]);
  bed = read_bed(f, "peer-bed");
}

int cmd_prepare(const Args& args) {
  Case c;
  c.R = std::atof(args.get("--R", "7").c_str());
  c.Lstar = std::atof(args.get("--Lstar", "0.43").c_str());
  c.n = std::atoi(args.get("--n", "5").c_str());
  c.mu = std::atof(args.get("--mu", "0").c_str());
  c.contact = contact_option(args.get("--contact", "hooke"));
  const int rods = std::atoi(args.get("--rods", "1000").c_str());
  const long equil = std::atol(args.get("--equil-steps", "40000").c_str());
  const std::string out = args.get("--out");
  if (out.empty()) die("prepare needs --out DIR");
  std::filesystem::create_directories(out);
  const Bed bed = load_or_build_bed(args.get("--bed-cache"));
  const TaskInput in = task_input(c, rods);
  const RodGeometry g = task_geometry(in);
  const BedImageGrid grid(bed);
  // The equilibration is frictionless whatever --mu: the state is that of the frictionless
  // case, and it holds no loaded tangential spring that the empty history at the window start
  // would drop (with friction a rod can stay wedged, its springs loaded, for good).
  const DynamicsParams dyn = make_dynamics(g, in.material, in.run.clip_attractive, in.run.skin_d_L,
                                           in.run.max_overlap_fraction);
  RodIntegrator integ(grid, g, dyn);
  std::vector<RodState> states;
  states.reserve(static_cast<std::size_t>(rods));
  long extra_max = 0;
  for (int i = 0; i < rods; ++i) {
    integ.reset(inside_bed(bed, g, i));
    for (long s = 0; s < equil; ++s)
      if (!integ.step()) die("equilibration failed (runaway overlap) for rod " + std::to_string(i));
    // End each rod's equilibration outside a collision (elastic energy below 1% of M g d_L):
    // run_task's energy-growth check counts kinetic + gravitational energy only, so a start in
    // the middle of a fast collision reads as a spurious energy gain when the spring releases.
    long extra = 0;
    while (integ.elastic_energy() > 0.01 * g.M_m_L) {
      if (++extra > 20000 || !integ.step())
        die("rod " + std::to_string(i) + " does not leave its contact");
    }
    extra_max = std::max(extra_max, extra);
    states.push_back(integ.state());
  }
  write_state(out + "/state.bin", bed, c, states);
  // LAMMPS's neighbour skin: 0.1 d_L (tuned on this machine: 0.05 and 0.2 d_L are slower).
  write_lammps(out, bed, g, in.material, states,
               std::atof(args.get("--lammps-skin", "0.1").c_str()), in.run);
  std::printf(
      "prepared R=%g L*=%g n=%d: %d rods, %ld equilibration steps (%.3f T, + at most %ld to end "
      "outside a collision), dt = %.6g s, sample every %lld steps\n",
      c.R, c.Lstar, c.n, rods, equil, static_cast<double>(equil) * g.dt_T, extra_max, g.dt_s,
      std::max<long long>(1, std::llround(0.05 / g.dt_T)));
  return 0;
}

int cmd_run(const Args& args) {
  Bed bed;
  Case c;
  std::vector<RodState> states;
  read_state(args.get("--state"), bed, c, states);
  c.mu = std::atof(args.get("--mu", "0").c_str());
  c.contact = contact_option(args.get("--contact", "hooke"));
  const long steps = std::atol(args.get("--steps", "0").c_str());
  const long sample = std::atol(args.get("--sample", "0").c_str());
  if (steps <= 0 || sample <= 0 || steps % sample != 0)
    die("run needs --steps N --sample S with S dividing N");
  int rods = static_cast<int>(states.size());
  if (args.has("--rods")) rods = std::min(rods, std::atoi(args.get("--rods").c_str()));
  TaskInput in = task_input(c, rods);
  const RodGeometry g0 = task_geometry(in);
  in.run.t_end_T = static_cast<double>(steps) * g0.dt_T;
  in.run.sample_dt_T = static_cast<double>(sample) * g0.dt_T;
  const std::string path = args.get("--dem-path", "simd");
  if (path != "simd" && path != "scalar") die("--dem-path must be simd or scalar");
  in.dem_path = path == "simd" ? DemPath::Simd : DemPath::Scalar;
  auto start = [&](std::int64_t rod) { return states[static_cast<std::size_t>(rod)]; };
  // --repeat k: k back-to-back runs (identical results), the median wall time is reported.
  const int repeat = std::max(1, std::atoi(args.get("--repeat", "1").c_str()));
  // Wall time and the process's CPU time (on a shared machine the wall time also counts the
  // time slices other processes take; LAMMPS reports both as Loop time and "% CPU use").
  std::vector<double> walls, cpus;
  TaskResult r;
  for (int k = 0; k < repeat; ++k) {
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    r = run_task(bed, in, 0, -1, {}, start);
    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpus.push_back(cpu_seconds() - c0);
    if (r.status != "done") die("run_task failed: " + r.failure_reason);
  }
  if (r.rod_steps != static_cast<std::int64_t>(rods) * steps)
    die("rod-steps " + std::to_string(r.rod_steps) + " != rods * steps (a rod was frozen?)");
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double s = median(walls), cs = median(cpus);
  std::printf(
      "rodperc_ns_per_rod_step %.4f rodperc_cpu_ns_per_rod_step %.4f rod_steps %lld wall_s %.4f",
      s / static_cast<double>(r.rod_steps) * 1e9, cs / static_cast<double>(r.rod_steps) * 1e9,
      static_cast<long long>(r.rod_steps), s);
  std::printf(" dem_lanes %d", r.dem_lanes);
  if (repeat > 1) {
    std::printf(" (median of %d:", repeat);
    for (double w : walls) std::printf(" %.2f", w / static_cast<double>(r.rod_steps) * 1e9);
    std::printf(")");
  }
  std::printf("\n");
  const std::string traj = args.get("--traj");
  if (!traj.empty()) {
    const int ns = r.n_samples;
    if (ns != steps / sample + 1) die("unexpected number of samples");
    for (const char* what : {"vz", "z"}) {
      std::ofstream f(traj + "_" + what + ".txt");
      const std::vector<float>& v = std::strcmp(what, "vz") == 0 ? r.traj_vz_V : r.traj_z_d_L;
      f << std::setprecision(9);
      for (int i = 0; i < rods; ++i) {
        for (int j = 0; j < ns; ++j) f << (j ? " " : "") << v[static_cast<std::size_t>(i) * ns + j];
        f << "\n";
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 2; i < argc; ++i) args.a.emplace_back(argv[i]);
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    if (cmd == "prepare") return cmd_prepare(args);
    if (cmd == "run") return cmd_run(args);
  } catch (const std::exception& e) {
    die(e.what());
  }
  std::fprintf(
      stderr,
      "usage: bench_peer_lammps prepare|run ... (see the head of bench/bench_peer_lammps.cpp)\n");
  return 2;
}
