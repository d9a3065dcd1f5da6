#include "index/stopping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "dem/percolation_run.hpp"
#include "index/jackknife.hpp"
#include "index/lsq.hpp"

namespace rodperc::index {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Sums {
  std::vector<double> s, s2;
  std::vector<int> n;
  explicit Sums(std::size_t k = 0) : s(k, 0.0), s2(k, 0.0), n(k, 0) {}
};

struct Eval {
  bool ok = false;
  std::string reason;
  double s_d = kNaN, t_d = kNaN, v = kNaN, k = kNaN, from = kNaN, rms = kNaN;
  int points = 0;
};

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// Model value and its derivatives in (v, t_d, k) at a = |dt|.
void model_grad(double a, double v, double td, double k, double& m, double g[3]) {
  const double s = v * td / (k + 1);
  if (a >= td) {
    m = s + v * (a - td);
    g[0] = td / (k + 1) + (a - td);
    g[1] = v / (k + 1) - v;
    g[2] = -v * td / ((k + 1) * (k + 1));
  } else {
    const double x = a / td, p = std::pow(x, k + 1);
    m = s * p;
    g[0] = td / (k + 1) * p;
    // d/dtd [v td/(k+1) (a/td)^(k+1)] = v/(k+1) p + v td/(k+1) * (k+1) (a/td)^k * (-a/td^2) = v
    // p/(k+1) - v p
    g[1] = v * p / (k + 1) - v * p;
    // d/dk: s' p + s p ln x, s' = -s/(k+1)
    g[2] = -s / (k + 1) * p + (x > 0 ? s * p * std::log(x) : 0.0);
  }
}

// The fit of the header on one set of bin sums; bin b is at dt = (b - k0) * dts.
Eval evaluate(const Sums& S, int k0, double dts, int rods, const StoppingParams& p) {
  Eval e;
  const int need = std::max(std::max(1, p.min_rods_per_point),
                            static_cast<int>(std::ceil(p.fit_min_fraction * rods)));
  std::vector<double> a, y;
  int first = -1;
  for (int b = 0; b <= k0; ++b) {
    if (S.n[b] < need) continue;
    if (first < 0) first = b;
    a.push_back((k0 - b) * dts);
    y.push_back(S.s[b] / S.n[b]);
  }
  e.points = static_cast<int>(a.size());
  if (e.points < std::max(4, p.min_fit_points)) {
    e.reason = "too few points of the aligned mean trajectory with at least " +
               std::to_string(need) + " rods (" + std::to_string(e.points) + " < " +
               std::to_string(std::max(4, p.min_fit_points)) + ")";
    return e;
  }
  const double span = a.front();
  e.from = -span;
  // Start: v from the far end, several t_d; keep the best.
  const int nfar =
      std::max(2, std::min(e.points / 4, static_cast<int>(std::lround(p.fit_window_T / dts))));
  double v0 = (y[0] - y[static_cast<std::size_t>(nfar - 1)]) /
              std::fmax(a[0] - a[static_cast<std::size_t>(nfar - 1)], 1e-12);
  if (!(v0 > 0)) v0 = y[0] / std::fmax(span, 1e-12);
  if (!(v0 > 0)) {
    e.reason = "the aligned mean trajectory does not fall towards the trap point";
    return e;
  }
  const std::size_t n = a.size();
  auto rf = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    Eigen::VectorXd r(n);
    double g[3], m;
    for (std::size_t i = 0; i < n; ++i) {
      model_grad(a[i], q(0), q(1), q(2), m, g);
      r(static_cast<Eigen::Index>(i)) = y[i] - m;
    }
    return r;
  };
  auto jf = [&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
    Eigen::MatrixXd J(n, 3);
    double g[3], m;
    for (std::size_t i = 0; i < n; ++i) {
      model_grad(a[i], q(0), q(1), q(2), m, g);
      for (int c = 0; c < 3; ++c) J(static_cast<Eigen::Index>(i), c) = -g[c];
    }
    return J;
  };
  auto valid = [&](const Eigen::VectorXd& q) {
    // t_d inside the followed range: beyond it v and t_d are not separately determined.
    return q(0) > 0 && q(1) > 0.1 * dts && q(1) < span && q(2) > -0.9 && q(2) <= 20 &&
           q.allFinite();
  };
  LmResult best, any;
  best.chi2 = any.chi2 = INFINITY;
  std::string why;
  for (double frac : {0.1, 0.2, 0.35, 0.5, 0.7, 0.9}) {
    for (double kstart : {0.5, 1.0, 2.0}) {
      Eigen::VectorXd q0(3);
      q0 << v0, frac * span, kstart;
      const LmResult r = levenberg_marquardt(rf, jf, q0, valid);
      if (r.ok && r.chi2 < best.chi2) best = r;
      if (r.p.size() == 3 && r.chi2 < any.chi2) any = r;
      if (!r.ok) why = r.reason;
    }
  }
  if (!best.ok && any.p.size() == 3 && any.p(1) > span - p.fit_window_T) {
    e.reason = "the mean trajectory decelerates over the whole followed range (" + num(span) +
               " T before the trap): no linear approach to depart from";
    return e;
  }
  if (!best.ok) {
    e.reason = "least-squares fit of the approach-and-deceleration model failed (" + why + ")";
    return e;
  }
  e.v = best.p(0);
  e.t_d = best.p(1);
  e.k = best.p(2);
  e.s_d = e.v * e.t_d / (e.k + 1);
  e.rms = std::sqrt(best.chi2 / static_cast<double>(n));
  if (e.t_d < 2 * dts) {
    e.reason = "no deceleration resolved (t_d = " + num(e.t_d) + " T, under two samples)";
    return e;
  }
  if (e.t_d > span - p.fit_window_T) {
    e.reason = "the deceleration (t_d = " + num(e.t_d) + " T) leaves less than " +
               num(p.fit_window_T) + " T of linear approach in the followed trajectories (" +
               num(span) + " T)";
    return e;
  }
  e.ok = true;
  return e;
}
}  // namespace

double stopping_model(double dt, double v, double td, double k) {
  double m, g[3];
  model_grad(std::fabs(dt), v, td, k, m, g);
  return m;
}

StoppingFit stopping_distance(const std::vector<const TaskResult*>& tasks, const StoppingParams& p,
                              StoppingCurve* curve) {
  StoppingFit out;
  out.s_d_d_L = out.s_d_err_d_L = out.dt_depart_T = out.v_approach_V = out.exponent = kNaN;
  out.fit_from_T = out.rms_d_L = kNaN;
  if (curve) *curve = StoppingCurve{};
  double dts = 0;
  for (const TaskResult* t : tasks) {
    if (!t || t->n_samples <= 0) continue;
    dts = task_sampling(t->input.run, t->geometry).interval_T;
    break;
  }
  if (!(dts > 0)) {
    out.reason = "no trajectories";
    return out;
  }
  const int k0 = static_cast<int>(std::lround(p.before_T / dts));
  const int K = k0 + static_cast<int>(std::lround(p.after_T / dts)) + 1;
  const int G0 = std::max(1, p.jackknife_groups);
  std::vector<Sums> grp(G0, Sums(K));
  std::vector<int> group_rods(G0, 0);
  int rods = 0;
  for (const TaskResult* t : tasks) {
    if (!t || t->n_samples <= 0) continue;
    const int ns = t->n_samples;
    if (t->traj_z_d_L.size() < t->rods.size() * static_cast<std::size_t>(ns)) continue;
    const double iv = task_sampling(t->input.run, t->geometry).interval_T;
    for (std::size_t i = 0; i < t->rods.size(); ++i) {
      const RodResult& r = t->rods[i];
      if (!r.arrested || r.arrest_time_T < 0 || !std::isfinite(r.arrest_depth_d_L)) continue;
      const long jt = std::lround(r.arrest_time_T / iv);
      const float* z = &t->traj_z_d_L[i * static_cast<std::size_t>(ns)];
      const int gi = rods % G0;
      Sums& S = grp[gi];
      bool used = false;
      for (int j = 0; j < ns; ++j) {
        const double tt = j * iv;
        const double dt = static_cast<double>(j - jt) * iv;
        if (dt < 0 && (r.entry_time_T < 0 || tt < r.entry_time_T + p.skip_after_entry_T)) continue;
        const int b = static_cast<int>(std::lround(dt / dts)) + k0;
        if (b < 0 || b >= K || !std::isfinite(z[j])) continue;
        const double dz = z[j] + r.arrest_depth_d_L;
        S.s[b] += dz;
        S.s2[b] += dz * dz;
        ++S.n[b];
        used = true;
      }
      if (used) ++group_rods[gi];
      rods += used ? 1 : 0;
    }
  }
  out.rods = rods;
  Sums all(K);
  for (const Sums& S : grp)
    for (int b = 0; b < K; ++b) {
      all.s[b] += S.s[b];
      all.s2[b] += S.s2[b];
      all.n[b] += S.n[b];
    }
  if (curve) {
    for (int b = 0; b < K; ++b) {
      if (all.n[b] < std::max(1, p.min_rods_per_point)) continue;
      const double n = all.n[b], mu = all.s[b] / n;
      curve->dt_T.push_back((b - k0) * dts);
      curve->dz_mean_d_L.push_back(mu);
      curve->dz_sd_d_L.push_back(
          n > 1 ? std::sqrt(std::fmax(0.0, (all.s2[b] - n * mu * mu) / (n - 1))) : 0.0);
      curve->rods.push_back(all.n[b]);
    }
  }
  if (rods < std::max(1, p.min_rods)) {
    out.reason = "too few arrested rods to align (" + std::to_string(rods) + " < " +
                 std::to_string(p.min_rods) + ")";
    return out;
  }
  const Eval e = evaluate(all, k0, dts, rods, p);
  out.points = e.points;
  out.fit_from_T = e.from;
  out.v_approach_V = e.v;
  out.exponent = e.k;
  out.rms_d_L = e.rms;
  out.dt_depart_T = -e.t_d;
  if (!e.ok) {
    out.reason = e.reason;
    return out;
  }
  out.ok = true;
  out.s_d_d_L = e.s_d;
  const int G = std::min(G0, rods);
  std::vector<double> loo;
  for (int g = 0; g < G && G >= 2; ++g) {
    Sums l(K);
    for (int b = 0; b < K; ++b) {
      l.s[b] = all.s[b] - grp[g].s[b];
      l.s2[b] = all.s2[b] - grp[g].s2[b];
      l.n[b] = all.n[b] - grp[g].n[b];
    }
    const Eval f = evaluate(l, k0, dts, rods - group_rods[g], p);
    if (f.ok) loo.push_back(f.s_d);
  }
  out.jackknife_groups = static_cast<int>(loo.size());
  if (loo.size() >= 2) out.s_d_err_d_L = jackknife_error(loo);
  return out;
}

}  // namespace rodperc::index
