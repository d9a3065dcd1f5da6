#include "index/stopping_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/percolation_run.hpp"
#include "index/jackknife.hpp"

namespace rodperc::index {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Bins {
  std::vector<double> s, s2;
  std::vector<int> n;
  explicit Bins(std::size_t k = 0) : s(k, 0.0), s2(k, 0.0), n(k, 0) {}
};

struct Eval {
  bool ok = false;
  std::string reason;
  double s_d = kNaN, v_app = kNaN, dt_onset = kNaN;
  int approach_points = 0;
  std::vector<double> dt, m, sd, v;  // the points used
  std::vector<int> rods;
};

// Slope of y on x by ordinary least squares (NaN with fewer than 2 distinct x).
double ols_slope(const double* x, const double* y, int n) {
  if (n < 2) return kNaN;
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0;
  for (int i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : kNaN;
}

// Which crossing of the speed threshold defines s_d (stopping_speed.hpp).
enum class Crossing { LastFromArrest, FirstFromApproach };

// Bin b is at dt = (b - k0) dts, b = 0 .. k0.
Eval evaluate(const Bins& B, int k0, double dts, int rods, const StoppingSpeedParams& p,
              Crossing crossing) {
  Eval e;
  const int need = std::max(
      {1, p.min_rods_per_point, static_cast<int>(std::ceil(p.min_fraction * rods - 1e-9))});
  for (int b = 0; b <= k0; ++b) {
    if (B.n[b] < need) continue;
    e.dt.push_back((b - k0) * dts);
    const double n = B.n[b], mu = B.s[b] / n;
    e.m.push_back(mu);
    e.sd.push_back(n > 1 ? std::sqrt(std::fmax(0.0, (B.s2[b] - n * mu * mu) / (n - 1))) : 0.0);
    e.rods.push_back(B.n[b]);
  }
  const int np = static_cast<int>(e.dt.size());
  std::vector<double> ax, ay;
  int last_approach = -1;
  for (int i = 0; i < np; ++i) {
    if (e.m[i] >= p.approach_lo_d_L && e.m[i] <= p.approach_hi_d_L) {
      ax.push_back(e.dt[i]);
      ay.push_back(e.m[i]);
      last_approach = i;
    }
  }
  e.approach_points = static_cast<int>(ax.size());
  // Smoothed local speed at every point.
  e.v.assign(np, kNaN);
  for (int i = 0, lo = 0, hi = 0; i < np; ++i) {
    while (lo < i && e.dt[i] - e.dt[lo] > 0.5 * p.smooth_T + 1e-12) ++lo;
    while (hi + 1 < np && e.dt[hi + 1] - e.dt[i] <= 0.5 * p.smooth_T + 1e-12) ++hi;
    const int n = hi - lo + 1;
    if (n >= 3) e.v[i] = -ols_slope(&e.dt[lo], &e.m[lo], n);
  }
  if (e.approach_points < std::max(2, p.min_approach_points)) {
    e.reason = "too few points of the aligned mean trajectory " +
               std::to_string(p.approach_lo_d_L).substr(0, 4) + " to " +
               std::to_string(p.approach_hi_d_L).substr(0, 4) + " d_L above the arrest point (" +
               std::to_string(e.approach_points) + " < " + std::to_string(p.min_approach_points) +
               ")";
    return e;
  }
  e.v_app = -ols_slope(ax.data(), ay.data(), e.approach_points);
  if (!(e.v_app > 0)) {
    e.reason = "no descent in the approach range";
    return e;
  }
  const double vt = p.speed_fraction * e.v_app;
  if (crossing == Crossing::LastFromArrest) {
    // Up from the arrest: the first point whose speed is back at the threshold ends the
    // deceleration; a dip of the noisy speed further up cannot move it.
    int i = np - 1;
    while (i > last_approach && !(std::isfinite(e.v[i]) && e.v[i] >= vt)) --i;
    if (i == np - 1) {
      e.reason = "the aligned mean speed never fell below " +
                 std::to_string(p.speed_fraction).substr(0, 4) + " of the approach speed";
      return e;
    }
    if (i <= last_approach) {
      e.reason = "the aligned mean speed is below " +
                 std::to_string(p.speed_fraction).substr(0, 4) +
                 " of the approach speed all the way up to the approach range";
      return e;
    }
    // Linear interpolation of the crossing between point i (at or above) and i + 1 (below).
    double h = e.m[i + 1];
    if (std::isfinite(e.v[i + 1]) && e.v[i] > e.v[i + 1])
      h = e.m[i] + (e.m[i + 1] - e.m[i]) * (e.v[i] - vt) / (e.v[i] - e.v[i + 1]);
    e.s_d = h;
    e.dt_onset = e.dt[i + 1];
    e.ok = true;
    return e;
  }
  for (int i = last_approach + 1; i < np; ++i) {
    if (!std::isfinite(e.v[i]) || e.v[i] >= vt) continue;
    // Linear interpolation of the crossing between the previous point and this one.
    double h = e.m[i];
    if (std::isfinite(e.v[i - 1]) && e.v[i - 1] > e.v[i] && e.v[i - 1] >= vt)
      h = e.m[i - 1] + (e.m[i] - e.m[i - 1]) * (e.v[i - 1] - vt) / (e.v[i - 1] - e.v[i]);
    e.s_d = h;
    e.dt_onset = e.dt[i];
    e.ok = true;
    return e;
  }
  e.reason = "the aligned mean speed never fell below " +
             std::to_string(p.speed_fraction).substr(0, 4) + " of the approach speed";
  return e;
}

}  // namespace

int arrest_sample(const float* z, int ns, double eps) {
  if (ns <= 0) return -1;
  const double zf = z[ns - 1];
  for (int j = ns - 1; j-- > 0;)
    if (!(std::fabs(static_cast<double>(z[j]) - zf) <= eps)) return j + 1;
  return 0;
}

StoppingSpeedFit stopping_distance_speed(const std::vector<const TaskResult*>& tasks,
                                         const StoppingSpeedParams& p, StoppingSpeedCurve* curve) {
  StoppingSpeedFit out;
  out.s_d_d_L = out.s_d_err_d_L = out.v_approach_V = out.dt_onset_T = kNaN;
  out.s_d_first_d_L = out.s_d_first_err_d_L = kNaN;
  if (curve) *curve = StoppingSpeedCurve{};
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
  const int G0 = std::max(1, p.jackknife_groups);
  std::vector<Bins> grp(G0, Bins(k0 + 1));
  std::vector<int> group_rods(G0, 0);
  int rods = 0;
  for (const TaskResult* t : tasks) {
    if (!t || t->n_samples <= 0) continue;
    const int ns = t->n_samples;
    if (t->traj_z_d_L.size() < t->rods.size() * static_cast<std::size_t>(ns)) continue;
    const double iv = task_sampling(t->input.run, t->geometry).interval_T;
    for (std::size_t i = 0; i < t->rods.size(); ++i) {
      const RodResult& r = t->rods[i];
      if (!r.arrested || r.entry_time_T < 0) continue;
      const float* z = &t->traj_z_d_L[i * static_cast<std::size_t>(ns)];
      const int ja = arrest_sample(z, ns, p.stop_eps_d_L);
      if (ja < 0) continue;
      const double za = z[ja];
      const int gi = rods % G0;
      bool used = false;
      for (int j = 0; j <= ja; ++j) {
        if (j * iv < r.entry_time_T + p.skip_after_entry_T || !std::isfinite(z[j])) continue;
        const int b = static_cast<int>(std::lround((j - ja) * iv / dts)) + k0;
        if (b < 0 || b > k0) continue;
        grp[gi].s[b] += z[j] - za;
        grp[gi].s2[b] += (z[j] - za) * (z[j] - za);
        ++grp[gi].n[b];
        used = true;
      }
      if (used) {
        ++group_rods[gi];
        ++rods;
      }
    }
  }
  out.rods = rods;
  Bins all(k0 + 1);
  for (const Bins& B : grp)
    for (int b = 0; b <= k0; ++b) {
      all.s[b] += B.s[b];
      all.s2[b] += B.s2[b];
      all.n[b] += B.n[b];
    }
  const Eval e = evaluate(all, k0, dts, rods, p, Crossing::LastFromArrest);
  const Eval first = evaluate(all, k0, dts, rods, p, Crossing::FirstFromApproach);
  if (curve) {
    curve->dt_T = e.dt;
    curve->dz_mean_d_L = e.m;
    curve->dz_sd_d_L = e.sd;
    curve->speed_V = e.v;
    curve->rods = e.rods;
  }
  if (rods < std::max(1, p.min_rods)) {
    out.reason = "too few arrested rods to align (" + std::to_string(rods) + " < " +
                 std::to_string(p.min_rods) + ")";
    return out;
  }
  out.approach_points = e.approach_points;
  out.v_approach_V = e.v_app;
  std::vector<double> loo, loo_first;
  for (int g = 0; g < std::min(G0, rods) && G0 >= 2; ++g) {
    Bins l(k0 + 1);
    for (int b = 0; b <= k0; ++b) {
      l.s[b] = all.s[b] - grp[g].s[b];
      l.s2[b] = all.s2[b] - grp[g].s2[b];
      l.n[b] = all.n[b] - grp[g].n[b];
    }
    const Eval f = evaluate(l, k0, dts, rods - group_rods[g], p, Crossing::LastFromArrest);
    if (f.ok) loo.push_back(f.s_d);
    const Eval f1 = evaluate(l, k0, dts, rods - group_rods[g], p, Crossing::FirstFromApproach);
    if (f1.ok) loo_first.push_back(f1.s_d);
  }
  if (first.ok) {
    out.s_d_first_d_L = first.s_d;
    if (loo_first.size() >= 2) out.s_d_first_err_d_L = jackknife_error(loo_first);
  }
  if (!e.ok) {
    out.reason = e.reason;
    return out;
  }
  out.ok = true;
  out.s_d_d_L = e.s_d;
  out.dt_onset_T = e.dt_onset;
  out.jackknife_groups = static_cast<int>(loo.size());
  if (loo.size() >= 2) out.s_d_err_d_L = jackknife_error(loo);
  return out;
}

}  // namespace rodperc::index
