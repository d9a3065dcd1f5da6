// Cost of the DEM in the percolating phase: ns per rod-step and per constituent-sphere-step,
// one core. Rods start inside the bed (uniform random positions at depth 2..Lz-1 d_L, at rest,
// rejecting overlaps) so that the timed steps are all percolation, not free fall.
//   bench_dem [rods] [t_end_T] [n_bed] [mu] [hooke|hertz]   (instruction counts: a small n_bed
//   under callgrind; mu > 0 times the frictional step, docs/physics.md sections 3.1 and 4.1;
//   hertz the Hertz law, section 3.2)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bed/bed_protocol.hpp"
#include "core/random.hpp"
#include "dem/percolation_run.hpp"
#include "rods_inside_bed.hpp"

using namespace rodperc;

using rodperc::bench::inside_bed;
using rodperc::bench::percolating_case;

int main(int argc, char** argv) {
  const int rods = argc > 1 ? std::atoi(argv[1]) : 200;
  const double t_end = argc > 2 ? std::atof(argv[2]) : 2.0;
  const int n_bed = argc > 3 ? std::atoi(argv[3]) : 3000;
  const double mu = argc > 4 ? std::atof(argv[4]) : 0.0;
  const std::string law = argc > 5 ? argv[5] : "hooke";
  if (law != "hooke" && law != "hertz") {
    std::fprintf(stderr, "bench_dem: contact law %s is not hooke or hertz\n", law.c_str());
    return 2;
  }
  const Bed bed = make_bed_for_seed(1, n_bed, Material{});
  struct Case {
    double R, Lstar;
    int n;
  } cases[] = {{7, 0.43, 5}, {7, 1.0, 11}};
  for (const Case& c : cases) {
    TaskInput in = percolating_case(c.R, c.Lstar, c.n, rods, t_end, true);  // all timed work
    in.run.mu = mu;
    in.run.contact = law == "hertz" ? ContactModel::Hertz : ContactModel::Hooke;
    const RodGeometry g = task_geometry(in);
    std::vector<RodState> starts;  // placed before timing: rejection sampling is slow
    for (int i = 0; i < rods; ++i) starts.push_back(inside_bed(bed, g, i));
    auto start = [&](std::int64_t rod) { return starts[static_cast<std::size_t>(rod)]; };
    const auto t0 = std::chrono::steady_clock::now();
    const TaskResult r = run_task(bed, in, 0, -1, {}, start);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double per_rod_step = s / static_cast<double>(r.rod_steps) * 1e9;
    std::printf(
        "R=%g L*=%g n=%d mu=%g %s: %lld rod-steps in %.2f s: %.2f ns/rod-step, %.2f "
        "ns/constituent-sphere-step, <Z>=%.3f\n",
        c.R, c.Lstar, c.n, mu, law.c_str(), static_cast<long long>(r.rod_steps), s, per_rod_step,
        per_rod_step / c.n,
        r.perc.samples ? r.perc.Z_sum / static_cast<double>(r.perc.samples) : 0.0);
  }
  return 0;
}
