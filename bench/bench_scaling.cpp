// How the DEM's cost grows: ns per rod-step against the bed size, against
// the number of rods, and across the phases of a task. One core; every figure of a table is
// measured in the same process, alternating the cases, medians of the repeats, in process CPU
// time (the machine is shared: wall time counts other processes' slices) and in wall time.
//
//   bench_scaling bed    [rods=200] [t_end_T=0.5] [repeats=3]
//       The paper's bed (make_bed_for_seed(1, 3000)) and the same bed tiled 2x2 and 4x4 in x, y
//       (12000 and 48000 spheres, same phi, same Lz, box scaled in x and y). The rods start
//       inside the first tile at the same places in every bed (bench/rods_inside_bed.hpp), so
//       they meet the same spheres: the rod-steps are the same and only the bed's size differs.
//   bench_scaling bed-protocol [n_bed=12000] [rods=200] [t_end_T=0.5]
//       A bed built by the protocol with aspect_x, aspect_y scaled by sqrt(n_bed/3000) (same
//       phi and Lz); prints the build time too. Slow: minutes for 12000 spheres.
//   bench_scaling write-bed FILE      the paper's 3000-sphere bed as text (for bed-one)
//   bench_scaling bed-one FILE K [rods=40] [t_end_T=3]
//       One run of n = 5, L* = 0.43 on the bed of FILE tiled K x K, for instruction counts
//       (valgrind --tool=callgrind --toggle-collect='*run_task*'; bench/cost_scaling.sh
//       --callgrind); prints "rod_steps N".
//   bench_scaling rods   [t_end_T=0.25] [repeats=3] [max_rods=10000]
//       100 .. 10000 rods inside the 3000-sphere bed.
//   bench_scaling phases [rods=100]
//       Real drops (rods start above the bed as in a campaign): runs to t_end = 1.4, 5, 20, 70, 150
//       T; the cost of each window is the difference of consecutive runs (a rod's trajectory does
//       not depend on t_end). Falling (0..1.4 T: 1 d_L of free fall), entering and percolating,
//       and, at L* = 0.71, mostly frozen (trapped rods are no longer integrated: rod-steps
//       excludes them, and the active fraction says how many are left).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bed/bed_protocol.hpp"
#include "bed/bed_text_io.hpp"
#include "dem/percolation_run.hpp"
#include "rods_inside_bed.hpp"

using namespace rodperc;

namespace {

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Bed tile(const Bed& b, int kx, int ky) {
  Bed t;
  t.box = b.box;
  t.box.Lx_d_L *= kx;
  t.box.Ly_d_L *= ky;
  for (int i = 0; i < kx; ++i)
    for (int j = 0; j < ky; ++j)
      for (std::size_t s = 0; s < b.size(); ++s) {
        t.x.push_back(b.x[s] + i * b.box.Lx_d_L);
        t.y.push_back(b.y[s] + j * b.box.Ly_d_L);
        t.z.push_back(b.z[s]);
        t.d.push_back(b.d[s]);
      }
  t.id = b.id + "-tiled" + std::to_string(kx) + "x" + std::to_string(ky);
  t.origin = "bench-tiled";
  t.protocol = b.protocol;
  return t;
}

struct Case {
  double R, Lstar;
  int n;
};
const Case kCases[] = {{7, 0.43, 5}, {7, 1.0, 11}};

TaskInput input_of(const Case& c, int rods, double t_end, bool never_freeze) {
  return rodperc::bench::percolating_case(c.R, c.Lstar, c.n, rods, t_end, never_freeze);
}

struct Timed {
  TaskResult r;
  double cpu = 0, wall = 0;
};
Timed timed_run(const Bed& bed, const TaskInput& in, const InitialState& start) {
  Timed t;
  const double c0 = cpu_now(), w0 = wall_now();
  t.r = run_task(bed, in, 0, -1, {}, start);
  t.cpu = cpu_now() - c0;
  t.wall = wall_now() - w0;
  return t;
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return INFINITY;
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, std::fabs(static_cast<double>(a[i]) - b[i]));
  return m;
}

double mean_Z(const TaskResult& r) {
  return r.perc.samples ? r.perc.Z_sum / static_cast<double>(r.perc.samples) : 0.0;
}

int bench_bed(int rods, double t_end, int repeats) {
  const auto b0 = wall_now();
  const Bed base = make_bed_for_seed(1, 3000, Material{});
  std::printf(
      "# bed: make_bed_for_seed(1, 3000) built in %.1f s; box %.3f x %.3f x %.3f d_L, phi %.4f\n",
      wall_now() - b0, base.box.Lx_d_L, base.box.Ly_d_L, base.box.Lz_d_L, base.packing_fraction());
  const std::vector<Bed> beds = {base, tile(base, 2, 2), tile(base, 4, 4)};
  std::printf(
      "# %d rods started inside the first 3000-sphere tile, %.2f T, never frozen; %d repeats, "
      "medians\n",
      rods, t_end, repeats);
  std::printf(
      "| case | spheres | box x, y [d_L] | phi | rod-steps | ns/rod-step CPU | wall | vs 3000 "
      "(CPU) | <Z> | max dz vs 3000 [d_L] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : kCases) {
    const TaskInput in = input_of(c, rods, t_end, true);
    const RodGeometry g = task_geometry(in);
    std::vector<RodState> starts;
    for (int i = 0; i < rods; ++i) starts.push_back(rodperc::bench::inside_bed(base, g, i));
    auto start = [&](std::int64_t rod) { return starts[static_cast<std::size_t>(rod)]; };
    std::vector<std::vector<double>> cpu(beds.size()), wall(beds.size());
    std::vector<TaskResult> res(beds.size());
    for (int rep = 0; rep < repeats; ++rep)
      for (std::size_t b = 0; b < beds.size(); ++b) {  // alternating: the load drifts
        Timed t = timed_run(beds[b], in, start);
        cpu[b].push_back(t.cpu / static_cast<double>(t.r.rod_steps) * 1e9);
        wall[b].push_back(t.wall / static_cast<double>(t.r.rod_steps) * 1e9);
        res[b] = std::move(t.r);
      }
    const double ref = median(cpu[0]);
    for (std::size_t b = 0; b < beds.size(); ++b)
      std::printf(
          "| n=%d L*=%g | %zu | %.2f x %.2f | %.4f | %lld | %.2f | %.2f | %.3f | %.3f | %.1e |\n",
          c.n, c.Lstar, beds[b].size(), beds[b].box.Lx_d_L, beds[b].box.Ly_d_L,
          beds[b].packing_fraction(), static_cast<long long>(res[b].rod_steps), median(cpu[b]),
          median(wall[b]), median(cpu[b]) / ref, mean_Z(res[b]),
          max_abs_diff(res[b].traj_z_d_L, res[0].traj_z_d_L));
    std::fflush(stdout);
  }
  return 0;
}

int bench_bed_protocol(int n_bed, int rods, double t_end) {
  BedProtocol p;  // paper defaults (make_bed_for_seed)
  p.seed = 1;
  p.n_bed = n_bed;
  const double s = std::sqrt(n_bed / 3000.0);
  p.aspect_x *= s;
  p.aspect_y *= s;
  const auto b0 = wall_now();
  const Bed bed = build_bed(p, Material{});
  const double built = wall_now() - b0;
  std::printf(
      "# protocol bed: %zu spheres, aspect %.2f:%.2f:%.2f, built in %.1f s; box %.3f x %.3f x %.3f "
      "d_L, phi %.4f\n",
      bed.size(), p.aspect_x, p.aspect_y, p.aspect_z, built, bed.box.Lx_d_L, bed.box.Ly_d_L,
      bed.box.Lz_d_L, bed.packing_fraction());
  for (const Case& c : kCases) {
    const TaskInput in = input_of(c, rods, t_end, true);
    const RodGeometry g = task_geometry(in);
    std::vector<RodState> starts;
    for (int i = 0; i < rods; ++i) starts.push_back(rodperc::bench::inside_bed(bed, g, i));
    auto start = [&](std::int64_t rod) { return starts[static_cast<std::size_t>(rod)]; };
    const Timed t = timed_run(bed, in, start);
    std::printf(
        "| n=%d L*=%g | %zu (protocol) | %.2f x %.2f | %.4f | %lld | %.2f | %.2f | <Z> %.3f |\n",
        c.n, c.Lstar, bed.size(), bed.box.Lx_d_L, bed.box.Ly_d_L, bed.packing_fraction(),
        static_cast<long long>(t.r.rod_steps), t.cpu / static_cast<double>(t.r.rod_steps) * 1e9,
        t.wall / static_cast<double>(t.r.rod_steps) * 1e9, mean_Z(t.r));
  }
  return 0;
}

int bench_bed_one(const std::string& file, int k, int rods, double t_end) {
  const Bed base = read_bed_text(file);
  const Bed bed = tile(base, k, k);
  const TaskInput in = input_of(kCases[0], rods, t_end, true);
  const RodGeometry g = task_geometry(in);
  std::vector<RodState> starts;
  for (int i = 0; i < rods; ++i) starts.push_back(rodperc::bench::inside_bed(base, g, i));
  auto start = [&](std::int64_t rod) { return starts[static_cast<std::size_t>(rod)]; };
  const TaskResult r = run_task(bed, in, 0, -1, {}, start);
  std::printf("spheres %zu rod_steps %lld\n", bed.size(), static_cast<long long>(r.rod_steps));
  return 0;
}

int bench_rods(double t_end, int repeats, int max_rods) {
  const Bed bed = make_bed_for_seed(1, 3000, Material{});
  std::vector<int> counts;
  for (int r : {100, 300, 1000, 3000, 10000})
    if (r <= max_rods) counts.push_back(r);
  std::printf("# rods inside the 3000-sphere bed, %.2f T, never frozen; %d repeats, medians\n",
              t_end, repeats);
  std::printf(
      "| case | rods | rod-steps | ns/rod-step CPU | wall | vs 100 rods (CPU) | trajectory buffers "
      "[MB] |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const Case& c : kCases) {
    const RodGeometry g = task_geometry(input_of(c, 1, t_end, true));
    std::vector<RodState> starts;
    for (int i = 0; i < counts.back(); ++i) starts.push_back(rodperc::bench::inside_bed(bed, g, i));
    auto start = [&](std::int64_t rod) { return starts[static_cast<std::size_t>(rod)]; };
    std::vector<std::vector<double>> cpu(counts.size()), wall(counts.size());
    std::vector<std::int64_t> steps(counts.size());
    std::vector<double> mb(counts.size());
    for (int rep = 0; rep < repeats; ++rep)
      for (std::size_t k = 0; k < counts.size(); ++k) {
        const Timed t = timed_run(bed, input_of(c, counts[k], t_end, true), start);
        cpu[k].push_back(t.cpu / static_cast<double>(t.r.rod_steps) * 1e9);
        wall[k].push_back(t.wall / static_cast<double>(t.r.rod_steps) * 1e9);
        steps[k] = t.r.rod_steps;
        mb[k] = 4.0 * static_cast<double>(t.r.traj_z_d_L.size() * 3) / 1e6;
      }
    for (std::size_t k = 0; k < counts.size(); ++k)
      std::printf("| n=%d L*=%g | %d | %lld | %.2f | %.2f | %.3f | %.2f |\n", c.n, c.Lstar,
                  counts[k], static_cast<long long>(steps[k]), median(cpu[k]), median(wall[k]),
                  median(cpu[k]) / median(cpu[0]), mb[k]);
    std::fflush(stdout);
  }
  return 0;
}

int bench_phases(int rods) {
  const Bed bed = make_bed_for_seed(1, 3000, Material{});
  const double ends[] = {1.4, 5, 20, 70, 150};
  const Case cases[] = {{7, 0.43, 5}, {7, 0.71, 8}};
  std::printf(
      "# real drops (campaign start), %d rods, 3000-sphere bed; window cost = difference of runs "
      "to t_end\n",
      rods);
  std::printf(
      "| case | window [T] | rod-steps in window | active rods (mean fraction) | trapped at end | "
      "ns/rod-step CPU | wall | ns per rod per step (CPU, frozen rods cost 0) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    double prev_t = 0, prev_cpu = 0, prev_wall = 0;
    std::int64_t prev_rs = 0, prev_steps = 0;
    for (double e : ends) {
      TaskInput in = input_of(c, rods, e, false);
      const Timed t = timed_run(bed, in, {});
      const double drs = static_cast<double>(t.r.rod_steps - prev_rs);
      const double dsteps = static_cast<double>(t.r.steps - prev_steps);
      const double dcpu = t.cpu - prev_cpu, dwall = t.wall - prev_wall;
      std::printf("| n=%d L*=%g | %.1f .. %.1f | %.0f | %.3f | %d | %.2f | %.2f | %.2f |\n", c.n,
                  c.Lstar, prev_t, e, drs, drs / (rods * dsteps), t.r.trapped_count(),
                  dcpu / drs * 1e9, dwall / drs * 1e9, dcpu / (rods * dsteps) * 1e9);
      std::fflush(stdout);
      prev_t = e;
      prev_cpu = t.cpu;
      prev_wall = t.wall;
      prev_rs = t.r.rod_steps;
      prev_steps = t.r.steps;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  auto arg = [&](int i, double dflt) { return argc > i ? std::atof(argv[i]) : dflt; };
  if (mode == "bed")
    return bench_bed(static_cast<int>(arg(2, 200)), arg(3, 0.5), static_cast<int>(arg(4, 3)));
  if (mode == "bed-protocol")
    return bench_bed_protocol(static_cast<int>(arg(2, 12000)), static_cast<int>(arg(3, 200)),
                              arg(4, 0.5));
  if (mode == "write-bed" && argc > 2) {
    write_bed_text(make_bed_for_seed(1, 3000, Material{}), argv[2]);
    return 0;
  }
  if (mode == "bed-one" && argc > 3)
    return bench_bed_one(argv[2], std::atoi(argv[3]), static_cast<int>(arg(4, 40)), arg(5, 3));
  if (mode == "rods")
    return bench_rods(arg(2, 0.25), static_cast<int>(arg(3, 3)), static_cast<int>(arg(4, 10000)));
  if (mode == "phases") return bench_phases(static_cast<int>(arg(2, 100)));
  std::fprintf(
      stderr, "usage: bench_scaling bed|bed-protocol|rods|phases [args] (see the file's header)\n");
  return 2;
}
