#include "index/percolation_velocity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "index/jackknife.hpp"

namespace rodperc {

namespace {

struct Line {
  bool ok = false;
  std::string reason;
  double slope = 0, intercept = 0, slope_err = 0;
  int points = 0;
  double x_first = 0, x_last = 0;
};

// OLS line through the bins holding at least min_count rods.
Line fit_bins(const std::vector<double>& sum_tau, const std::vector<double>& sum_z,
              const std::vector<int>& count, int min_count, int min_points) {
  Line out;
  std::vector<double> xs, ys;
  for (std::size_t k = 0; k < count.size(); ++k) {
    if (count[k] >= std::max(1, min_count)) {
      xs.push_back(sum_tau[k] / count[k]);
      ys.push_back(sum_z[k] / count[k]);
    }
  }
  out.points = static_cast<int>(xs.size());
  const int need = std::max(3, min_points);
  if (out.points < need) {
    out.reason = "too few points of z_bar(t) to fit (" + std::to_string(out.points) + " < " +
                 std::to_string(need) + ")";
    return out;
  }
  const Eigen::Index m = out.points;
  Eigen::MatrixXd X(m, 2);
  Eigen::VectorXd y(m);
  const double x0 = xs.front();  // centre tau for conditioning
  for (Eigen::Index i = 0; i < m; ++i) {
    X(i, 0) = 1.0;
    X(i, 1) = xs[static_cast<std::size_t>(i)] - x0;
    y(i) = ys[static_cast<std::size_t>(i)];
  }
  double xm = 0;
  for (double x : xs) xm += x - x0;
  xm /= static_cast<double>(m);
  double sxx = 0;
  for (double x : xs) sxx += (x - x0 - xm) * (x - x0 - xm);
  if (!(sxx > 0)) {
    out.reason = "all fit points at the same time";
    return out;
  }
  const Eigen::Vector2d beta = X.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd resid = y - X * beta;
  const double s2 = resid.squaredNorm() / static_cast<double>(m - 2);
  out.ok = true;
  out.slope = beta(1);
  out.slope_err = std::sqrt(s2 / sxx);
  out.intercept = beta(0) - beta(1) * x0;
  out.x_first = xs.front();
  out.x_last = xs.back();
  return out;
}

}  // namespace

int min_rods_in_bin(const PercolationVelocityParams& p, int entered) {
  return std::max(
      {1, p.min_rods_per_point,
       static_cast<int>(std::ceil(p.min_rod_fraction * static_cast<double>(entered) - 1e-9))});
}

PercolationVelocity percolation_velocity(const TaskResult& res,
                                         const PercolationVelocityParams& p) {
  return percolation_velocity(std::vector<const TaskResult*>{&res}, p, nullptr);
}

PercolationVelocity percolation_velocity(const std::vector<const TaskResult*>& tasks_in,
                                         const PercolationVelocityParams& p, ZbarCurve* curve) {
  PercolationVelocity out;
  std::vector<const TaskResult*> tasks;
  for (const TaskResult* t : tasks_in)
    if (t) tasks.push_back(t);
  out.tasks = static_cast<int>(tasks.size());
  if (curve) *curve = ZbarCurve{};
  double dts = 0;
  int nbins = 0;
  bool any_traj = false;
  for (const TaskResult* t : tasks) {
    const int ns = t->n_samples;
    const std::size_t n_rods = t->rods.size();
    if (ns <= 0 || n_rods == 0) continue;
    if (t->traj_z_d_L.size() < n_rods * static_cast<std::size_t>(ns)) {
      out.reason = "trajectories shorter than rods x samples";
      return out;
    }
    const double iv = task_sampling(t->input.run, t->geometry).interval_T;
    if (!(iv > 0)) {
      out.reason = "no sample interval";
      return out;
    }
    if (!any_traj) dts = iv;
    any_traj = true;
    nbins = std::max(nbins, static_cast<int>(std::ceil(static_cast<double>(ns) * iv / dts)) + 1);
  }
  if (!any_traj) {
    out.reason = "no trajectories";
    return out;
  }
  // Bins of tau per jackknife group: every sample from the rod's entry until its trap.
  const int G0 = std::max(1, p.jackknife_groups);
  std::vector<std::vector<double>> g_tau(G0, std::vector<double>(nbins, 0.0)), g_z = g_tau;
  std::vector<std::vector<int>> g_cnt(G0, std::vector<int>(nbins, 0));
  std::vector<double> c_sum2(nbins, 0.0);
  std::vector<int>
      rod_last_bin;  // per entered rod: its last bin (for the count of rods in the fit)
  std::vector<int> g_entered(G0, 0);
  int entered = 0;
  for (const TaskResult* t : tasks) {
    const int ns = t->n_samples;
    if (ns <= 0) continue;
    const double iv = task_sampling(t->input.run, t->geometry).interval_T;
    for (std::size_t i = 0; i < t->rods.size(); ++i) {
      const RodResult& r = t->rods[i];
      if (r.entry_time_T < 0) continue;  // never entered the bed
      const int g = entered % G0;
      int last = -1;
      const float* z = &t->traj_z_d_L[i * static_cast<std::size_t>(ns)];
      for (int j = 0; j < ns; ++j) {
        const double tt = static_cast<double>(j) * iv;
        if (r.arrested && tt >= r.arrest_time_T) break;  // at rest from then on
        const double tau = tt - r.entry_time_T;
        if (tau < 0) continue;
        const double zj = z[j];
        if (!std::isfinite(zj)) continue;
        const int k = static_cast<int>(std::floor(tau / dts + 0.5));
        if (k < 0 || k >= nbins) continue;
        g_tau[g][k] += tau;
        g_z[g][k] += zj;
        ++g_cnt[g][k];
        c_sum2[k] += zj * zj;
        last = k;
      }
      rod_last_bin.push_back(last);
      ++g_entered[g];
      ++entered;
    }
  }
  if (entered == 0) {
    out.reason = "no percolating rods (none entered the bed)";
    return out;
  }
  const int G = std::min(G0, entered);
  std::vector<double> s_tau(nbins, 0.0), s_z(nbins, 0.0);
  std::vector<int> s_cnt(nbins, 0);
  for (int g = 0; g < G; ++g)
    for (int k = 0; k < nbins; ++k) {
      s_tau[k] += g_tau[g][k];
      s_z[k] += g_z[g][k];
      s_cnt[k] += g_cnt[g][k];
    }
  if (curve) {
    for (int k = 0; k < nbins; ++k) {
      if (s_cnt[k] < std::max(1, p.min_rods_per_point)) continue;
      const double n = s_cnt[k], mu = s_z[k] / n;
      curve->tau_T.push_back(s_tau[k] / n);
      curve->z_mean_d_L.push_back(mu);
      curve->z_sd_d_L.push_back(
          n > 1 ? std::sqrt(std::fmax(0.0, (c_sum2[k] - n * mu * mu) / (n - 1))) : 0.0);
      curve->rods.push_back(s_cnt[k]);
    }
  }
  // Bins of few rods are left out of both the start search and the fit: a flat tail of a few
  // slow rods would otherwise carry most of the lever arm.
  const int min_count = min_rods_in_bin(p, entered);
  out.min_rods_in_bin = min_count;
  // The fit starts at the first bin past the entry transient: tau >= skip_after_entry_T and the
  // mean of all the rods of the bin below z = -min_depth. The cut is on the bin, never on single
  // samples (a per-sample depth cut would keep only the faster rods at early tau and bias v_p low).
  int k_start = -1;
  for (int k = 0; k < nbins && k_start < 0; ++k)
    if (s_cnt[k] >= min_count && s_tau[k] / s_cnt[k] >= p.skip_after_entry_T &&
        s_z[k] / s_cnt[k] < -p.min_depth_d_L)
      k_start = k;
  int rods_used = 0;
  for (int last : rod_last_bin) rods_used += k_start >= 0 && last >= k_start;
  out.rods = rods_used;
  if (k_start < 0 || rods_used == 0) {
    out.reason = "no percolating rods past the entry transient (mean centre below z = -" +
                 std::to_string(p.min_depth_d_L).substr(0, 4) + " d_L at least " +
                 std::to_string(p.skip_after_entry_T).substr(0, 4) + " T after entry)";
    return out;
  }
  auto cut = [&](std::vector<double> v) {
    for (int k = 0; k < k_start; ++k) v[k] = 0;
    return v;
  };
  auto cut_i = [&](std::vector<int> v) {
    for (int k = 0; k < k_start; ++k) v[k] = 0;
    return v;
  };
  const Line all = fit_bins(cut(s_tau), cut(s_z), cut_i(s_cnt), min_count, p.min_points);
  out.points = all.points;
  if (!all.ok) {
    out.reason = all.reason;
    return out;
  }
  out.ok = true;
  out.vp_V = -all.slope;
  out.vp_err_ols_V = all.slope_err;
  out.intercept_d_L = all.intercept;
  out.tau_first_T = all.x_first;
  out.tau_last_T = all.x_last;
  // Delete-one-group jackknife.
  std::vector<double> loo;
  if (G >= 2) {
    std::vector<double> l_tau(nbins), l_z(nbins);
    std::vector<int> l_cnt(nbins);
    for (int g = 0; g < G; ++g) {
      for (int k = 0; k < nbins; ++k) {
        l_tau[k] = s_tau[k] - g_tau[g][k];
        l_z[k] = s_z[k] - g_z[g][k];
        l_cnt[k] = s_cnt[k] - g_cnt[g][k];
      }
      const Line f = fit_bins(cut(l_tau), cut(l_z), cut_i(l_cnt),
                              min_rods_in_bin(p, entered - g_entered[g]), p.min_points);
      if (f.ok) loo.push_back(-f.slope);
    }
  }
  out.jackknife_groups = static_cast<int>(loo.size());
  if (loo.size() >= 2) {
    out.vp_err_V = index::jackknife_error(loo);
  } else {
    out.vp_err_V = out.vp_err_ols_V;
    out.vp_err_is_ols = true;
  }
  return out;
}

}  // namespace rodperc
