#include "dem/percolation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "core/random.hpp"
#include "dem/bed_image_grid.hpp"
#include "dem/rod_block.hpp"
#include "dem/rod_run.hpp"
#include "dem/run_parameters.hpp"

namespace rodperc {

TaskSampling task_sampling(const RunParams& run, const RodGeometry& geom) {
  TaskSampling s;
  const double dt = geom.dt_T;
  s.n_steps = static_cast<std::int64_t>(std::ceil(run.t_end_T / dt - 1e-9));
  s.sample_steps = std::max<std::int64_t>(1, std::llround(run.sample_dt_T / dt));
  s.n_samples = static_cast<int>(s.n_steps / s.sample_steps) + 1;
  s.interval_T = static_cast<double>(s.sample_steps) * dt;
  return s;
}

RodGeometry task_geometry(const TaskInput& in) {
  validate_run_params(in.run);  // the parameter table's ranges (dem/run_parameters.hpp)
  return RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material, in.run.dt_fraction,
                             in.run.mass_model(), in.run.contact);
}

std::int64_t arrest_tick_steps(const RunParams& run, const RodGeometry& geom) {
  return std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::floor(run.arrest_resolution_T / geom.dt_T)));
}

RodState initial_rod_state(const PeriodicBox& box, const RodGeometry& geom, std::uint64_t seed,
                           std::int64_t rod, double drop_gap_d_L) {
  RandomStream rs(seed, StreamKind::Rod, static_cast<std::uint64_t>(rod));
  RodState s;
  s.r[0] = rs.uniform() * box.Lx_d_L;
  s.r[1] = rs.uniform() * box.Ly_d_L;
  s.r[2] = drop_gap_d_L + 0.5 * geom.l_d_L;
  rs.unit_vector(s.u[0], s.u[1], s.u[2]);
  return s;
}

TaskResult run_task(const Bed& bed, const TaskInput& in, int rod_begin, int rod_end,
                    const RodProgress& progress, const InitialState& initial) {
  const auto t0 = std::chrono::steady_clock::now();
  TaskResult res;
  res.input = in;
  res.geometry = task_geometry(in);
  res.bed_id = bed.id;
  const RodGeometry& g = res.geometry;
  const RunParams& rp = in.run;
  if (rod_end < 0) rod_end = rp.n_rods;
  if (rod_begin < 0 || rod_begin > rod_end || rod_end > rp.n_rods)
    throw InputError("rod range [" + std::to_string(rod_begin) + ", " + std::to_string(rod_end) +
                     ") is outside [0, " + std::to_string(rp.n_rods) + ")");
  res.input.n = g.n;

  const BedImageGrid grid(bed);
  const DynamicsParams dyn =
      make_dynamics(g, in.material, rp.clip_attractive, rp.skin_d_L, rp.max_overlap_fraction, rp.mu,
                    rp.kt_ratio, rp.gammat_ratio);
  RodRunTask task;
  task.in = &in;
  task.g = &g;
  task.res = &res;
  task.sampling = task_sampling(rp, g);
  task.tick_steps = arrest_tick_steps(rp, g);
  task.rod_begin = rod_begin;
  const int n_samples = task.sampling.n_samples;
  const int n_rods = rod_end - rod_begin;
  const TaskResult header = res;
  auto size_result = [&] {
    res = header;
    res.n_samples = n_samples;
    res.rods.resize(n_rods);
    res.traj_z_d_L.assign(static_cast<std::size_t>(n_rods) * n_samples, 0.f);
    res.traj_theta_deg.assign(res.traj_z_d_L.size(), 0.f);
    res.traj_vz_V.assign(res.traj_z_d_L.size(), 0.f);
    // Traced rods: index < trace_rods, i.e. the first n_trace rods of this range.
    res.n_trace = std::clamp(std::min(rp.trace_rods, rod_end) - rod_begin, 0, n_rods);
    const std::size_t trace_size = static_cast<std::size_t>(res.n_trace) * n_samples;
    for (auto* v :
         {&res.trace_x_d_L, &res.trace_y_d_L, &res.trace_ux, &res.trace_uy, &res.trace_uz})
      v->assign(trace_size, 0.f);
  };
  size_result();
  const std::function<RodState(std::int64_t)> start = [&](std::int64_t rod) {
    return initial ? initial(rod) : initial_rod_state(bed.box, g, in.seed, rod, rp.drop_gap_d_L);
  };

  // Every width runs the same step (src/dem/rod_step.hpp). A numerical failure on a vector
  // width (rare) reruns the task on the scalar one, rod after rod, which reports the first
  // failing rod of the range exactly.
  if (in.dem_path == DemPath::Simd) {
    int reported = 0;
    const bool ok = run_rods_block(
        grid, dyn, task, start,
        [&](int k) {
          reported = k;
          if (progress) progress(k);
        },
        best_lane_kernel(), false);
    if (!ok) {
      size_result();
      run_rods_block(
          grid, dyn, task, start,
          [&](int k) {
            if (progress && k > reported) progress(k);
          },
          lane_kernel_scalar(), true);
    }
  } else {
    run_rods_block(grid, dyn, task, start, progress, lane_kernel_scalar(), true);
  }
  combine_rods(res, g.dt_T);  // the task's sums from the rods' own, in rod order
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace rodperc
