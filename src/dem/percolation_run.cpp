#include "dem/percolation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/random.hpp"
#include "dem/bed_image_grid.hpp"
#include "dem/rod_block.hpp"
#include "dem/rod_run.hpp"

namespace rodperc {

namespace {

void check_run_params(const RunParams& p) {
  auto bad = [](const std::string& name, double v, const std::string& range) {
    std::ostringstream os;
    os << name << " = " << v << " is invalid: " << range;
    throw InputError(os.str());
  };
  if (p.n_rods < 1 || p.n_rods > 100000000) bad("rods", p.n_rods, "need 1 <= rods <= 1e8");
  if (!(p.t_end_T > 0) || !(p.t_end_T <= 1e7))
    bad("t_end", p.t_end_T, "need 0 < t_end <= 1e7 (units of T)");
  if (!(p.sample_dt_T > 0) || !(p.sample_dt_T <= p.t_end_T))
    bad("sample_dt", p.sample_dt_T, "need 0 < sample_dt <= t_end");
  if (!(p.trap_window_T > 0)) bad("trap_window", p.trap_window_T, "need > 0");
  if (!(p.trap_threshold_V > 0)) bad("trap_threshold", p.trap_threshold_V, "need > 0");
  if (!(p.confirm_window_T >= 0)) bad("confirm_window", p.confirm_window_T, "need >= 0");
  if (!(p.percolating_vz_V >= 0)) bad("percolating_vz", p.percolating_vz_V, "need >= 0");
  if (!(p.skin_d_L > 0) || p.skin_d_L > 1) bad("skin", p.skin_d_L, "need 0 < skin <= 1 d_L");
  if (p.contact_sample_per_rod < 0 || p.contact_sample_per_rod > 1000)
    bad("contact_sample_per_rod", p.contact_sample_per_rod, "need 0..1000");
  if (!(p.max_overlap_fraction > 0))
    bad("max_overlap_fraction", p.max_overlap_fraction, "need > 0");
  if (!(p.drop_gap_d_L >= 0.5) || p.drop_gap_d_L > 1000)
    bad("drop_gap", p.drop_gap_d_L,
        "need 0.5 <= drop_gap <= 1000 d_L (the top bed spheres reach 0.5 d_L above z = 0: a "
        "lower rod starts inside them)");
  if (!(p.eps_arrest_d_L > 0) || p.eps_arrest_d_L > 10)
    bad("eps_arrest", p.eps_arrest_d_L, "need 0 < eps_arrest <= 10 d_L");
  if (!(p.rest_time_T > 0)) bad("rest_time", p.rest_time_T, "need rest_time > 0 (units of T)");
  if (!(p.arrest_resolution_T > 0) || p.arrest_resolution_T > 0.01)
    bad("arrest_resolution", p.arrest_resolution_T, "need 0 < arrest_resolution <= 0.01 T");
  if (!(p.unpause_descent_d_L > 0)) bad("unpause_descent", p.unpause_descent_d_L, "need > 0 d_L");
  if (p.trace_rods < 0 || p.trace_rods > 100000000)
    bad("trace_rods", p.trace_rods, "need 0 <= trace_rods <= 1e8");
}

}  // namespace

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
  check_run_params(in.run);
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
