#include "index/percolation_velocity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace rodperc {

TaskSampling task_sampling(const RunParams& run, const RodGeometry& geom) {
  // Mirrors run_task (dem/percolation_run.cpp): the store preallocates with these numbers and
  // checks every result against them.
  TaskSampling s;
  const double dt = geom.dt_T;
  s.n_steps = static_cast<std::int64_t>(std::ceil(run.t_end_T / dt - 1e-9));
  s.sample_steps = std::max<std::int64_t>(1, std::llround(run.sample_dt_T / dt));
  s.n_samples = static_cast<int>(s.n_steps / s.sample_steps) + 1;
  s.interval_T = static_cast<double>(s.sample_steps) * dt;
  return s;
}

PercolationVelocity percolation_velocity(const TaskResult& res, const PercolationVelocityParams& p) {
  PercolationVelocity out;
  const int ns = res.n_samples;
  const int n_rods = static_cast<int>(res.rods.size());
  if (ns <= 0 || n_rods == 0) {
    out.reason = "no trajectories";
    return out;
  }
  if (res.traj_z_d_L.size() < static_cast<std::size_t>(n_rods) * static_cast<std::size_t>(ns)) {
    out.reason = "trajectories shorter than rods x samples";
    return out;
  }
  const double dts = task_sampling(res.input.run, res.geometry).interval_T;
  if (!(dts > 0)) {
    out.reason = "no sample interval";
    return out;
  }
  // Bins of tau on the sample grid: tau in [0, (ns - 1) dts].
  std::vector<double> sum_tau(ns, 0.0), sum_z(ns, 0.0);
  std::vector<int> count(ns, 0);
  int rods_used = 0;
  for (int i = 0; i < n_rods; ++i) {
    const RodResult& r = res.rods[i];
    if (r.entry_time_T < 0) continue;  // never entered the bed
    bool used = false;
    const float* z = &res.traj_z_d_L[static_cast<std::size_t>(i) * ns];
    for (int j = 0; j < ns; ++j) {
      const double t = static_cast<double>(j) * dts;
      if (r.trapped && t >= r.trap_time_T) break;  // trapped from then on
      const double tau = t - r.entry_time_T;
      if (tau < p.skip_after_entry_T) continue;
      const double zj = z[j];
      if (!std::isfinite(zj) || !(zj < -p.min_depth_d_L)) continue;
      const int k = static_cast<int>(std::floor(tau / dts + 0.5));
      if (k < 0 || k >= ns) continue;
      sum_tau[k] += tau;
      sum_z[k] += zj;
      ++count[k];
      used = true;
    }
    rods_used += used ? 1 : 0;
  }
  out.rods = rods_used;
  if (rods_used == 0) {
    out.reason = "no percolating rods (none entered and fell below the entry transient)";
    return out;
  }
  std::vector<double> xs, ys;
  for (int k = 0; k < ns; ++k) {
    if (count[k] >= std::max(1, p.min_rods_per_point)) {
      xs.push_back(sum_tau[k] / count[k]);
      ys.push_back(sum_z[k] / count[k]);
    }
  }
  out.points = static_cast<int>(xs.size());
  if (out.points < std::max(3, p.min_points)) {
    out.reason = "too few points of z_bar(t) to fit (" + std::to_string(out.points) + " < " +
                 std::to_string(std::max(3, p.min_points)) + ")";
    return out;
  }
  const Eigen::Index m = out.points;
  Eigen::MatrixXd X(m, 2);
  Eigen::VectorXd y(m);
  const double x0 = xs.front();  // centre tau for conditioning
  for (Eigen::Index i = 0; i < m; ++i) {
    X(i, 0) = 1.0;
    X(i, 1) = xs[i] - x0;
    y(i) = ys[i];
  }
  const Eigen::Vector2d beta = X.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd resid = y - X * beta;
  double xm = 0;
  for (double x : xs) xm += x - x0;
  xm /= static_cast<double>(m);
  double sxx = 0;
  for (double x : xs) sxx += (x - x0 - xm) * (x - x0 - xm);
  if (!(sxx > 0)) {
    out.reason = "all fit points at the same time";
    return out;
  }
  const double s2 = resid.squaredNorm() / static_cast<double>(m - 2);
  out.ok = true;
  out.vp_V = -beta(1);
  out.vp_err_V = std::sqrt(s2 / sxx);
  out.intercept_d_L = beta(0) - beta(1) * x0;
  out.tau_first_T = xs.front();
  out.tau_last_T = xs.back();
  return out;
}

}  // namespace rodperc
