#include "index/store_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace rodperc::index {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using K = Column::Kind;

std::string num(double x, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

bool same(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::fmax(1.0, std::fabs(a) + std::fabs(b)); }

// A loaded task.
struct Item {
  int row = 0;
  std::string id;
  const TaskResult* result = nullptr;
};

struct Group {
  double R = 0, Lstar = 0, A = 0;
  int n = 0;  // -1: several
  std::vector<const Item*> tasks;
};

std::string join_ints(const std::set<long long>& v) {
  std::string s;
  for (long long x : v) {
    if (!s.empty()) s += ';';
    s += std::to_string(x);
  }
  return s;
}

// Columns shared by the tasks, groups_n and groups tables.
void add_group_columns(Table& t, bool per_task, bool curves, const IndexParams& p) {
  if (per_task) {
    t.add("row", K::I64, "1", "row of /tasks");
    t.add("id", K::Str, "", "task id");
  }
  t.add("R", K::F64, "1", "size ratio d_L / d_S");
  t.add("Lstar", K::F64, "1", "L* = l / d_L");
  t.add("A", K::F64, "1", "aspect ratio l / d_S");
  t.add("n", K::I64, "1", "constituent spheres (-1: several n pooled, see n_values)");
  t.add("n_values", K::Str, "", "the n of the pooled tasks, ';'-separated");
  if (per_task) t.add("seed", K::I64, "1", "seed of the rods' initial conditions");
  t.add("tasks", K::I64, "1", "tasks pooled");
  t.add("seeds", K::I64, "1", "distinct seeds pooled");
  t.add("task_rows", K::Str, "", "rows of /tasks pooled, ';'-separated");
  t.add("t_end_T", K::F64, "T", "shortest run of the pooled tasks");
  t.add("rods", K::I64, "1", "rods (N)");
  t.add("entered", K::I64, "1", "rods whose centre crossed z = 0");
  t.add("trapped", K::I64, "1", "rods trapped by the detector at the end of the run");
  t.add("trapped_fraction", K::F64, "1", "detector-trapped rods / N at the end of the run");
  t.add("trapped_fraction_err", K::F64, "1", "binomial standard error sqrt(f (1 - f) / N)");
  t.add("arrested", K::I64, "1", "arrested rods: trapped or caged (N_trap of the trapping analysis)");
  t.add("caged", K::I64, "1", "caged rods: at rest for rest_time at the end without meeting the trap criterion");
  t.add("unpaused", K::I64, "1", "rods that rested for rest_time and then descended further");
  t.add("arrested_fraction", K::F64, "1", "arrested rods / N at the end of the run");
  t.add("arrested_fraction_err", K::F64, "1", "binomial standard error");
  t.add("passing", K::I64, "1", "regime: 1 passing, 0 trapping, -1 undecided (rule: docs/index.md)");
  t.add("regime", K::Str, "", "passing, trapping or undecided");
  t.add("lambda_lo_d_L", K::F64, "d_L", "lower end of the exact 95% interval of lambda (exposure rule)");
  t.add("lambda_hi_d_L", K::F64, "d_L", "upper end (inf: no rod arrested)");
  t.add("depth_percolated_d_L", K::F64, "d_L", "D_perc: mean final depth of the rods not arrested");
  t.add("false_stops", K::I64, "1", "stops followed by motion, summed over rods");
  t.add("trap_depth_mean_d_L", K::F64, "d_L", "mean arrest depth of the arrested rods");
  t.add("trap_depth_max_d_L", K::F64, "d_L", "deepest arrest");
  t.add("lambda_d_L", K::F64, "d_L", "penetration length: least-squares fit of N_trap/N = 1 - exp(z/lambda), free rods censored (docs/index.md)");
  t.add("lambda_err_d_L", K::F64, "d_L", "standard error of lambda (covariance of the fit, scaled by chi2/dof when > 1)");
  t.add("lambda_chi2_dof", K::F64, "1", "chi2 / dof of the lambda fit");
  t.add("lambda_points", K::I64, "1", "depth points of the cumulative fraction fitted");
  t.add("lambda_trapped_in_range", K::I64, "1", "arrested rods in the fitted depth range");
  t.add("lambda_censored", K::I64, "1", "rods not arrested, censored inside the fitted range (at their final depth)");
  t.add("lambda_depth_max_d_L", K::F64, "d_L", "end of the fitted range (deepest arrest with min_at_risk rods at risk)");
  t.add("lambda_ml_d_L", K::F64, "d_L", "maximum-likelihood lambda (exponential, rods not arrested censored), a check");
  t.add("lambda_ml_err_d_L", K::F64, "d_L", "its standard error lambda_ml / sqrt(N_arrested)");
  t.add("lambda_reason", K::Str, "", "why lambda is NaN");
  t.add("vp_V", K::F64, "V", "percolation velocity v_p~ = -slope of z_bar(tau), pooled over the tasks");
  t.add("vp_err_V", K::F64, "V", "standard error of v_p (jackknife over groups of rods)");
  t.add("vp_err_ols_V", K::F64, "V", "OLS standard error of the slope (underestimates: correlated points)");
  t.add("vp_points", K::I64, "1", "z_bar(tau) points fitted");
  t.add("vp_rods", K::I64, "1", "rods contributing to the fit");
  t.add("vp_intercept_d_L", K::F64, "d_L", "intercept of the fitted line z_bar = intercept - v_p tau");
  t.add("vp_tau_first_T", K::F64, "T", "first fitted tau");
  t.add("vp_tau_last_T", K::F64, "T", "last fitted tau");
  t.add("vp_reason", K::Str, "", "why v_p is NaN");
  t.add("vp_collapsed", K::F64, "1", "v_p~ / sqrt(R - R_p) (R_p: attribute R_p of /index)");
  t.add("vp_collapsed_err", K::F64, "1", "its standard error");
  t.add("vp_collapsed_reason", K::Str, "", "why vp_collapsed is NaN");
  t.add("perc_samples", K::I64, "1", "percolating samples");
  t.add("Z_mean_in_contact", K::F64, "1", "<Z> of percolating rods: Z_sum / samples_in_contact (the paper's)");
  t.add("Z_mean_in_contact_err", K::F64, "1", "its jackknife error over the pooled tasks (NaN with one task)");
  t.add("Z_mean", K::F64, "1", "Z_sum / samples (free flight included)");
  t.add("Krot_over_Ktra", K::F64, "1", "K_rot^rms / K_tra^rms of percolating rods, from the pooled moments");
  t.add("Krot_over_Ktra_err", K::F64, "1", "its jackknife error over the pooled tasks (NaN with one task)");
  t.add("Krot_reason", K::Str, "", "why Krot_over_Ktra is NaN");
  t.add("v_rms_V", K::F64, "V", "RMS of |v - <v>| over percolating samples");
  t.add("omega_rms_T", K::F64, "1/T", "RMS of |omega| over percolating samples");
  t.add("s_d_d_L", K::F64, "d_L", "stopping distance: height above the arrest point where the aligned mean speed falls below speed_fraction of the approach speed (docs/index.md)");
  t.add("s_d_err_d_L", K::F64, "d_L", "its jackknife error over groups of arrested rods");
  t.add("s_d_v_approach_V", K::F64, "V", "approach speed: slope of the aligned mean 2-5 d_L above the arrest point");
  t.add("s_d_dt_onset_T", K::F64, "T", "dt = t - t_arrest of the point that defines s_d");
  t.add("s_d_rods", K::I64, "1", "arrested rods aligned");
  t.add("s_d_reason", K::Str, "", "why s_d is NaN");
  t.add("s_d_model_d_L", K::F64, "d_L", "second estimate: departure of the aligned mean from a linear approach (model fit, docs/index.md)");
  t.add("s_d_model_err_d_L", K::F64, "d_L", "its jackknife error over groups of arrested rods");
  t.add("s_d_model_dt_depart_T", K::F64, "T", "-t_d: time before the arrest at which the mean leaves the linear approach");
  t.add("s_d_model_v_approach_V", K::F64, "V", "speed v of the linear approach (model fit)");
  t.add("s_d_model_exponent", K::F64, "1", "k: speed falls as (|dt|/t_d)^k during the deceleration");
  t.add("s_d_model_fit_from_T", K::F64, "T", "earliest fitted dt");
  t.add("s_d_model_rms_d_L", K::F64, "d_L", "RMS residual of the model fit");
  t.add("s_d_model_reason", K::Str, "", "why s_d_model is NaN");
  t.add("Z_trap_mean", K::F64, "1", "mean contact number Z of the arrested rods (trap, or run end if caged)");
  t.add("distinct_trap_mean", K::F64, "1", "mean number of distinct bed spheres touched by arrested rods");
  t.add("Z_trap_hist", K::I64, "1", "arrested rods with Z = 0 .. 16 contacts (16: 16 or more)", kMaxZ + 1);
  t.add("distinct_trap_hist", K::I64, "1", "arrested rods touching 0 .. 16 distinct bed spheres", kMaxZ + 1);
  t.add("theta_trap_hist", K::I64, "1", "arrested rods' axis polar angle, 5-degree bins over [0, 90]", kThetaBins);
  t.add("P_theta_trap", K::F64, "1", "P_r(theta)/sin(theta) of arrested rods (1: isotropic)", kThetaBins);
  t.add("contact_trap_hist", K::I64, "1", "contact polar angle on the bed sphere of detector-trapped rods, 5-degree bins over [0, 180]",
        kContactAngleBins);
  t.add("P_c_trap", K::F64, "1", "P_c(theta)/sin(theta) of trapped rods' contacts (1/2: isotropic)", kContactAngleBins);
  t.add("theta_perc_hist", K::I64, "1", "percolating samples' axis polar angle, 5-degree bins over [0, 90]", kThetaBins);
  t.add("P_theta_perc", K::F64, "1", "P_r(theta)/sin(theta) of percolating rods (1: isotropic)", kThetaBins);
  t.add("vz_by_theta_V", K::F64, "V", "mean v_z of percolating samples per theta bin (NaN: empty)", kThetaBins);
  t.add("contact_perc_hist", K::I64, "1", "contact polar angle of percolating samples, 5-degree bins over [0, 180]",
        kContactAngleBins);
  t.add("P_c_perc", K::F64, "1", "P_c(theta)/sin(theta) of percolating rods' contacts (1/2: isotropic)",
        kContactAngleBins);
  if (curves) {
    const auto w1 = static_cast<std::size_t>(std::max(2, p.trapfrac_points));
    t.add("trapfrac_depth_d_L", K::F64, "d_L", "depth D (= -z) of the trapped-fraction curve", w1, "trapfrac");
    t.add("trapfrac", K::F64, "1", "N_trap(D) / N: rods arrested above depth D over all rods", w1, "trapfrac");
    t.add("trapfrac_km", K::F64, "1", "Kaplan-Meier arrested fraction (rods not arrested censored at their depth)", w1,
          "trapfrac");
    t.add("trapfrac_fit", K::F64, "1", "1 - exp(-D/lambda) at the fitted lambda (NaN: no fit)", w1, "trapfrac");
    const auto w2 = static_cast<std::size_t>(std::max(2, p.max_curve_points));
    t.add("zbar_tau_T", K::F64, "T", "time since entry tau (bin mean) of z_bar(tau)", w2, "zbar");
    t.add("zbar_d_L", K::F64, "d_L", "z_bar: mean height of the rods still percolating", w2, "zbar");
    t.add("zbar_sd_d_L", K::F64, "d_L", "standard deviation over those rods", w2, "zbar");
    t.add("zbar_rods", K::F64, "1", "rods in the bin", w2, "zbar");
    const auto w3 = w2;  // decimated like z_bar when longer
    t.add("stop_dt_T", K::F64, "T", "dt = t - t_arrest of the aligned trajectories (arrest sample at stop_speed_eps_d_L, as s_d)", w3, "stop");
    t.add("stop_dz_d_L", K::F64, "d_L", "mean dz = z - z_arrest over the arrested rods", w3, "stop");
    t.add("stop_sd_d_L", K::F64, "d_L", "standard deviation of dz (the 1 sigma band)", w3, "stop");
    t.add("stop_rods", K::F64, "1", "rods in the bin", w3, "stop");
    t.add("stop_speed_V", K::F64, "V", "speed of the aligned mean, -d(dz)/d(dt) smoothed over smooth_T (NaN: too few points)", w3, "stop");
  }
}

std::vector<double> as_double(const std::vector<int>& v) { return std::vector<double>(v.begin(), v.end()); }

template <class T>
std::vector<T> decimate(const std::vector<T>& v, std::size_t every) {
  if (every <= 1) return v;
  std::vector<T> o;
  for (std::size_t i = 0; i < v.size(); i += every) o.push_back(v[i]);
  return o;
}

std::string key_of(const Group& g, bool with_n) {
  std::string s = "R=" + num(g.R) + " L*=" + num(g.Lstar);
  if (with_n && g.n > 0) s += " n=" + std::to_string(g.n);
  return s;
}

// One row of a group table; returns the quantities that could not be computed.
void fill_group_row(Table& t, std::size_t row, const Group& g, bool per_task, bool curves, const IndexParams& p,
                    const std::string& key, std::vector<Unfitted>& unfitted) {
  auto miss = [&](const std::string& what, const std::string& why) {
    unfitted.push_back(Unfitted{t.name, key, what, why});
  };
  std::vector<const TaskResult*> res;
  std::set<long long> rows, seeds, ns;
  double t_end = INFINITY;
  for (const Item* it : g.tasks) {
    res.push_back(it->result);
    rows.insert(it->row);
    seeds.insert(static_cast<long long>(it->result->input.seed));
    ns.insert(it->result->geometry.n);
    t_end = std::fmin(t_end, it->result->input.run.t_end_T);
  }
  if (per_task) {
    t.set_int("row", row, g.tasks.front()->row);
    t.set_str("id", row, g.tasks.front()->id);
    t.set_int("seed", row, static_cast<std::int64_t>(g.tasks.front()->result->input.seed));
  }
  t.set("R", row, g.R);
  t.set("Lstar", row, g.Lstar);
  t.set("A", row, g.A);
  t.set_int("n", row, ns.size() == 1 ? *ns.begin() : -1);
  t.set_str("n_values", row, join_ints(ns));
  t.set_int("tasks", row, static_cast<std::int64_t>(g.tasks.size()));
  t.set_int("seeds", row, static_cast<std::int64_t>(seeds.size()));
  t.set_str("task_rows", row, join_ints(rows));
  t.set("t_end_T", row, t_end);

  // ---- trapping: arrested rods (trapped or caged) at their arrest depth ----
  std::int64_t N = 0, entered = 0, false_stops = 0, ndet = 0, ncaged = 0, nunpaused = 0;
  std::vector<double> trap_d, free_d;
  std::vector<std::int64_t> zh(kMaxZ + 1, 0), dh(kMaxZ + 1, 0), th(kThetaBins, 0), ch(kContactAngleBins, 0);
  double zsum = 0, dsum = 0;
  for (const TaskResult* r : res) {
    for (const RodResult& rr : r->rods) {
      ++N;
      entered += rr.entry_time_T >= 0;
      false_stops += rr.false_stops;
      ndet += rr.trapped;
      ncaged += rr.caged;
      nunpaused += rr.unpaused;
      if (rr.arrested) {
        trap_d.push_back(rr.arrest_depth_d_L);
        // At rest: the trap's contacts for detector-trapped rods, the run end's for caged ones.
        const int Z = rr.trapped ? rr.Z_trap : rr.Z_end;
        const int D = rr.trapped ? rr.distinct_trap : rr.distinct_end;
        const double theta = rr.trapped ? rr.theta_trap_deg : rr.theta_end_deg;
        ++zh[std::clamp(Z, 0, kMaxZ)];
        ++dh[std::clamp(D, 0, kMaxZ)];
        zsum += Z;
        dsum += D;
        ++th[std::clamp(static_cast<int>(theta / 5.0), 0, kThetaBins - 1)];
        if (rr.trapped) {
          for (int k = 0; k < std::min(rr.Z_trap, kTrapContactSlots); ++k) {
            const double a = rr.contact_polar_trap_deg[k];
            if (std::isfinite(a)) ++ch[std::clamp(static_cast<int>(a / 5.0), 0, kContactAngleBins - 1)];
          }
        }
      } else {
        free_d.push_back(-rr.final_z_d_L);
      }
    }
  }
  const auto ntrap = static_cast<std::int64_t>(trap_d.size());
  const double Nd = static_cast<double>(N);
  t.set_int("rods", row, N);
  t.set_int("entered", row, entered);
  t.set_int("trapped", row, ndet);
  t.set_int("arrested", row, ntrap);
  t.set_int("caged", row, ncaged);
  t.set_int("unpaused", row, nunpaused);
  t.set_int("false_stops", row, false_stops);
  const RegimeCall rc = classify_regime(trap_d, free_d, p.regime);
  t.set_int("passing", row, rc.regime == Regime::Passing ? 1 : rc.regime == Regime::Trapping ? 0 : -1);
  t.set_str("regime", row, to_string(rc.regime));
  t.set("lambda_lo_d_L", row, rc.lambda_lo_d_L);
  t.set("lambda_hi_d_L", row, rc.lambda_hi_d_L);
  t.set("depth_percolated_d_L", row, rc.depth_percolated_d_L);
  if (N > 0) {
    const double f = static_cast<double>(ndet) / Nd;
    t.set("trapped_fraction", row, f);
    t.set("trapped_fraction_err", row, std::sqrt(f * (1 - f) / Nd));
    const double fa = static_cast<double>(ntrap) / Nd;
    t.set("arrested_fraction", row, fa);
    t.set("arrested_fraction_err", row, std::sqrt(fa * (1 - fa) / Nd));
  }
  if (ntrap > 0) {
    double s = 0, mx = -INFINITY;
    for (double d : trap_d) {
      s += d;
      mx = std::fmax(mx, d);
    }
    t.set("trap_depth_mean_d_L", row, s / static_cast<double>(ntrap));
    t.set("trap_depth_max_d_L", row, mx);
    t.set("Z_trap_mean", row, zsum / static_cast<double>(ntrap));
    t.set("distinct_trap_mean", row, dsum / static_cast<double>(ntrap));
  }
  t.set_int_array("Z_trap_hist", row, zh);
  t.set_int_array("distinct_trap_hist", row, dh);
  t.set_int_array("theta_trap_hist", row, th);
  t.set_array("P_theta_trap", row, density_over_sin(th, 0, 90));
  t.set_int_array("contact_trap_hist", row, ch);
  t.set_array("P_c_trap", row, density_over_sin(ch, 0, 180));

  const TrapLengthFit lf = fit_trap_length(trap_d, free_d, p.trap);
  t.set("lambda_d_L", row, lf.ok ? lf.lambda_d_L : kNaN);
  t.set("lambda_err_d_L", row, lf.ok ? lf.lambda_err_d_L : kNaN);
  t.set("lambda_chi2_dof", row, lf.ok && lf.dof > 0 ? lf.chi2 / lf.dof : kNaN);
  t.set_int("lambda_points", row, lf.points);
  t.set_int("lambda_trapped_in_range", row, lf.trapped_in_range);
  t.set_int("lambda_censored", row, lf.censored);
  t.set("lambda_depth_max_d_L", row, ntrap > 0 ? lf.depth_max_d_L : kNaN);
  t.set("lambda_ml_d_L", row, lf.lambda_ml_d_L);
  t.set("lambda_ml_err_d_L", row, lf.lambda_ml_err_d_L);
  t.set_str("lambda_reason", row, lf.ok ? "" : lf.reason);
  if (!lf.ok) miss("lambda", lf.reason);

  // ---- percolation velocity ----
  ZbarCurve zc;
  const PercolationVelocity vp = percolation_velocity(res, p.vp, curves ? &zc : nullptr);
  t.set("vp_V", row, vp.ok ? vp.vp_V : kNaN);
  t.set("vp_err_V", row, vp.ok ? vp.vp_err_V : kNaN);
  t.set("vp_err_ols_V", row, vp.ok ? vp.vp_err_ols_V : kNaN);
  t.set_int("vp_points", row, vp.points);
  t.set_int("vp_rods", row, vp.rods);
  t.set("vp_intercept_d_L", row, vp.ok ? vp.intercept_d_L : kNaN);
  t.set("vp_tau_first_T", row, vp.ok ? vp.tau_first_T : kNaN);
  t.set("vp_tau_last_T", row, vp.ok ? vp.tau_last_T : kNaN);
  t.set_str("vp_reason", row, vp.ok ? "" : vp.reason);
  if (!vp.ok) miss("v_p", vp.reason);
  std::string cr;
  if (!vp.ok) cr = "no v_p";
  else if (!(g.R > p.R_p)) cr = "R = " + num(g.R) + " <= R_p = " + num(p.R_p) + ": sqrt(R - R_p) undefined";
  if (cr.empty()) {
    const double s = std::sqrt(g.R - p.R_p);
    t.set("vp_collapsed", row, vp.vp_V / s);
    t.set("vp_collapsed_err", row, vp.vp_err_V / s);
  } else if (vp.ok) {
    miss("v_p/sqrt(R - R_p)", cr);
  }
  t.set_str("vp_collapsed_reason", row, cr);

  // ---- percolating statistics (pooled moments) ----
  auto pooled = [&](std::size_t skip) {
    TaskResult acc;
    acc.geometry = res.front()->geometry;
    for (std::size_t i = 0; i < res.size(); ++i)
      if (i != skip) acc.perc.add(res[i]->perc);
    return acc;
  };
  const TaskResult all = pooled(res.size());
  const PercolatingStats& ps = all.perc;
  t.set_int("perc_samples", row, ps.samples);
  auto zic = [](const PercolatingStats& s) {
    return s.samples_in_contact > 0 ? s.Z_sum / static_cast<double>(s.samples_in_contact) : kNaN;
  };
  t.set("Z_mean_in_contact", row, zic(ps));
  t.set("Z_mean", row, ps.samples > 0 ? ps.Z_sum / static_cast<double>(ps.samples) : kNaN);
  const double Kr = all.Krot_over_Ktra();
  t.set("Krot_over_Ktra", row, Kr);
  t.set("v_rms_V", row, all.v_rms_V());
  t.set("omega_rms_T", row, all.omega_rms_T());
  std::string kreason;
  if (ps.samples == 0) kreason = "no percolating samples";
  else if (!std::isfinite(Kr)) kreason = "no translational fluctuation";
  t.set_str("Krot_reason", row, kreason);
  if (!kreason.empty()) miss("K_rot/K_tra", kreason);
  if (res.size() >= 2 && ps.samples > 0) {
    std::vector<double> kz, kk;
    for (std::size_t i = 0; i < res.size(); ++i) {
      const TaskResult l = pooled(i);
      kz.push_back(zic(l.perc));
      kk.push_back(l.Krot_over_Ktra());
    }
    auto jack = [](const std::vector<double>& v) {
      std::vector<double> f;
      for (double x : v)
        if (std::isfinite(x)) f.push_back(x);
      if (f.size() < 2) return kNaN;
      double mu = 0;
      for (double x : f) mu += x;
      mu /= static_cast<double>(f.size());
      double ss = 0;
      for (double x : f) ss += (x - mu) * (x - mu);
      const double n = static_cast<double>(f.size());
      return std::sqrt((n - 1) / n * ss);
    };
    t.set("Z_mean_in_contact_err", row, jack(kz));
    t.set("Krot_over_Ktra_err", row, jack(kk));
  }
  std::vector<std::int64_t> pth(ps.theta_hist, ps.theta_hist + kThetaBins);
  std::vector<std::int64_t> pch(ps.contact_angle_hist, ps.contact_angle_hist + kContactAngleBins);
  std::vector<double> vzt(kThetaBins, kNaN);
  for (int k = 0; k < kThetaBins; ++k)
    if (pth[k] > 0) vzt[k] = ps.vz_sum_by_theta_V[k] / static_cast<double>(pth[k]);
  t.set_int_array("theta_perc_hist", row, pth);
  t.set_array("P_theta_perc", row, density_over_sin(pth, 0, 90));
  t.set_array("vz_by_theta_V", row, vzt);
  t.set_int_array("contact_perc_hist", row, pch);
  t.set_array("P_c_perc", row, density_over_sin(pch, 0, 180));

  // ---- stopping: speed of the aligned mean (primary) and the model fit (second) ----
  StoppingSpeedCurve sc;
  const StoppingSpeedFit ss = stopping_distance_speed(res, p.stop_speed, curves ? &sc : nullptr);
  t.set("s_d_d_L", row, ss.ok ? ss.s_d_d_L : kNaN);
  t.set("s_d_err_d_L", row, ss.ok ? ss.s_d_err_d_L : kNaN);
  t.set("s_d_v_approach_V", row, ss.v_approach_V);
  t.set("s_d_dt_onset_T", row, ss.dt_onset_T);
  t.set_int("s_d_rods", row, ss.rods);
  t.set_str("s_d_reason", row, ss.ok ? "" : ss.reason);
  if (!ss.ok) miss("s_d", ss.reason);
  const StoppingFit sf = stopping_distance(res, p.stop);
  t.set("s_d_model_d_L", row, sf.ok ? sf.s_d_d_L : kNaN);
  t.set("s_d_model_err_d_L", row, sf.ok ? sf.s_d_err_d_L : kNaN);
  t.set("s_d_model_dt_depart_T", row, sf.dt_depart_T);
  t.set("s_d_model_v_approach_V", row, sf.v_approach_V);
  t.set("s_d_model_fit_from_T", row, sf.fit_from_T);
  t.set("s_d_model_exponent", row, sf.exponent);
  t.set("s_d_model_rms_d_L", row, sf.rms_d_L);
  t.set_str("s_d_model_reason", row, sf.ok ? "" : sf.reason);
  if (!sf.ok) miss("s_d_model", sf.reason);

  if (curves) {
    const Column* c1 = t.find("trapfrac");
    const std::size_t w1 = c1->width;
    std::vector<double> dd(w1), ff(w1), fm(w1, kNaN);
    std::vector<double> sorted = trap_d;
    for (double& d : sorted) d = std::fmax(d, 0.0);
    std::sort(sorted.begin(), sorted.end());
    const double dmax = sorted.empty() ? 1.0 : std::fmax(sorted.back(), 1e-9);
    for (std::size_t k = 0; k < w1; ++k) {
      dd[k] = dmax * static_cast<double>(k) / static_cast<double>(w1 - 1);
      const auto cnt = std::upper_bound(sorted.begin(), sorted.end(), dd[k]) - sorted.begin();
      ff[k] = N > 0 ? static_cast<double>(cnt) / Nd : kNaN;
      if (lf.ok) fm[k] = trapped_fraction_model(dd[k], lf.lambda_d_L);
    }
    t.set_array("trapfrac_depth_d_L", row, dd);
    t.set_array("trapfrac", row, ff);
    t.set_array("trapfrac_km", row, trapped_fraction_km(trap_d, free_d, dd));
    t.set_array("trapfrac_fit", row, fm);
    const std::size_t w2 = t.find("zbar_d_L")->width;
    const std::size_t every = (zc.tau_T.size() + w2 - 1) / w2;
    t.set_array("zbar_tau_T", row, decimate(zc.tau_T, every));
    t.set_array("zbar_d_L", row, decimate(zc.z_mean_d_L, every));
    t.set_array("zbar_sd_d_L", row, decimate(zc.z_sd_d_L, every));
    t.set_array("zbar_rods", row, decimate(as_double(zc.rods), every));
    const std::size_t w3 = t.find("stop_dt_T")->width;
    const std::size_t ev3 = (sc.dt_T.size() + w3 - 1) / w3;
    t.set_array("stop_dt_T", row, decimate(sc.dt_T, ev3));
    t.set_array("stop_dz_d_L", row, decimate(sc.dz_mean_d_L, ev3));
    t.set_array("stop_sd_d_L", row, decimate(sc.dz_sd_d_L, ev3));
    t.set_array("stop_rods", row, decimate(as_double(sc.rods), ev3));
    t.set_array("stop_speed_V", row, decimate(sc.speed_V, ev3));
  }
}

std::vector<Group> make_groups(const std::vector<const Item*>& tasks, bool by_n, bool by_task) {
  std::vector<Group> out;
  for (const Item* it : tasks) {
    const TaskResult& r = *it->result;
    const double R = r.geometry.size_ratio, L = r.geometry.Lstar;
    const int n = r.geometry.n;
    Group* g = nullptr;
    if (!by_task)
      for (Group& c : out)
        if (same(c.R, R) && same(c.Lstar, L) && (!by_n || c.n == n)) g = &c;
    if (!g) {
      out.push_back(Group{R, L, r.geometry.A, n, {}});
      g = &out.back();
    }
    if (g->n != n) g->n = -1;
    g->tasks.push_back(it);
  }
  std::stable_sort(out.begin(), out.end(), [](const Group& a, const Group& b) {
    if (!same(a.R, b.R)) return a.R < b.R;
    if (!same(a.Lstar, b.Lstar)) return a.Lstar < b.Lstar;
    return a.n < b.n;
  });
  return out;
}

Table group_table(const std::string& name, const std::string& desc, bool per_task, bool curves, const IndexParams& p) {
  Table t;
  t.name = name;
  t.description = desc;
  t.key_columns = per_task ? std::vector<std::string>{"row", "R", "Lstar", "n", "seed"}
                           : std::vector<std::string>{"R", "Lstar", "n"};
  add_group_columns(t, per_task, curves, p);
  return t;
}

void append_groups(Table& t, const std::vector<Group>& groups, bool per_task, bool curves, bool with_n,
                   const IndexParams& p, std::vector<Unfitted>& unfitted) {
  for (const Group& g : groups) {
    std::string key = key_of(g, with_n || per_task);
    if (per_task)
      key += " seed=" + std::to_string(g.tasks.front()->result->input.seed) + " (row " +
             std::to_string(g.tasks.front()->row) + ")";
    const std::size_t row = t.rows;
    t.resize(row + 1);
    fill_group_row(t, row, g, per_task, curves, p, key, unfitted);
  }
}

Table critical_table(const Table& groups, const IndexParams& p, std::vector<Unfitted>& unfitted) {
  Table t;
  t.name = "critical";
  t.description = "per R: critical trapping length L*_c and prefactor c from lambda/d_L = c/(L* - L*_c)";
  t.key_columns = {"R"};
  t.add("R", K::F64, "1", "size ratio");
  t.add("groups", K::I64, "1", "(R, L*) groups at this R");
  t.add("points", K::I64, "1", "trapping groups with a lambda, fitted");
  t.add("Lstar_c", K::F64, "1", "critical trapping length L*_c");
  t.add("Lstar_c_err", K::F64, "1", "its standard error");
  t.add("c", K::F64, "1", "prefactor c");
  t.add("c_err", K::F64, "1", "its standard error");
  t.add("correlation", K::F64, "1", "correlation of c and L*_c");
  t.add("chi2_dof", K::F64, "1", "chi2 / dof (NaN: dof = 0)");
  t.add("Lstar_pass_max", K::F64, "1", "longest L* classified passing at this R");
  t.add("Lstar_trap_min", K::F64, "1", "shortest L* classified trapping at this R");
  t.add("reason", K::Str, "", "why L*_c is NaN");
  const Column* R = groups.find("R");
  const Column* L = groups.find("Lstar");
  const Column* lam = groups.find("lambda_d_L");
  const Column* err = groups.find("lambda_err_d_L");
  const Column* pass = groups.find("passing");
  std::vector<double> Rs;
  for (std::size_t i = 0; i < groups.rows; ++i) {
    bool seen = false;
    for (double r : Rs) seen = seen || same(r, R->f[i]);
    if (!seen) Rs.push_back(R->f[i]);
  }
  std::sort(Rs.begin(), Rs.end());
  t.resize(Rs.size());
  for (std::size_t k = 0; k < Rs.size(); ++k) {
    std::vector<double> x, y, e;
    double pass_max = kNaN, trap_min = kNaN;
    std::int64_t n = 0;
    for (std::size_t i = 0; i < groups.rows; ++i) {
      if (!same(R->f[i], Rs[k])) continue;
      ++n;
      if (pass->i[i] == 1) pass_max = std::isnan(pass_max) ? L->f[i] : std::fmax(pass_max, L->f[i]);
      if (pass->i[i] == 0) trap_min = std::isnan(trap_min) ? L->f[i] : std::fmin(trap_min, L->f[i]);
      // Only trapping points: a passing or undecided L* has no finite penetration length to fit.
      if (pass->i[i] == 0 && std::isfinite(lam->f[i])) {
        x.push_back(L->f[i]);
        y.push_back(lam->f[i]);
        e.push_back(err->f[i]);
      }
    }
    CriticalLengthFit f;
    if (Rs[k] <= p.R_t) {
      f.points = static_cast<int>(x.size());
      f.reason = "R = " + num(Rs[k]) + " <= R_t = " + num(p.R_t) +
                 ": spheres trap too, so every length traps and no critical length bounds a passing regime";
      f.Lstar_c = f.Lstar_c_err = f.c = f.c_err = kNaN;
    } else {
      f = fit_critical_length(x, y, e, p.critical);
    }
    t.set("R", k, Rs[k]);
    t.set_int("groups", k, n);
    t.set_int("points", k, f.points);
    t.set("Lstar_pass_max", k, pass_max);
    t.set("Lstar_trap_min", k, trap_min);
    if (f.ok) {
      t.set("Lstar_c", k, f.Lstar_c);
      t.set("Lstar_c_err", k, f.Lstar_c_err);
      t.set("c", k, f.c);
      t.set("c_err", k, f.c_err);
      t.set("correlation", k, f.correlation);
      t.set("chi2_dof", k, f.dof > 0 ? f.chi2 / f.dof : kNaN);
    } else {
      t.set_str("reason", k, f.reason);
      unfitted.push_back(Unfitted{"critical", "R=" + num(Rs[k]), "L*_c", f.reason});
    }
  }
  return t;
}

}  // namespace

std::vector<double> density_over_sin(const std::vector<std::int64_t>& hist, double lo, double hi) {
  std::vector<double> out(hist.size(), kNaN);
  double total = 0;
  for (std::int64_t h : hist) total += static_cast<double>(h);
  if (!(total > 0) || hist.empty()) return out;
  const double deg = M_PI / 180.0, w = (hi - lo) / static_cast<double>(hist.size());
  for (std::size_t k = 0; k < hist.size(); ++k) {
    const double a = lo + w * static_cast<double>(k), b = a + w;
    const double solid = std::cos(a * deg) - std::cos(b * deg);
    out[k] = static_cast<double>(hist[k]) / total / solid;
  }
  return out;
}

const Table* StoreIndex::find(const std::string& name) const {
  for (const Table& t : tables)
    if (t.name == name) return &t;
  return nullptr;
}

StoreIndex build_index(const std::vector<IndexTask>& all, const TaskLoader& load, const IndexParams& p) {
  StoreIndex idx;
  idx.params = p;
  Table ex;
  ex.name = "excluded";
  ex.description = "tasks left out of the index (not finished, failed or corrupt)";
  ex.key_columns = {"row"};
  ex.add("row", K::I64, "1", "row of /tasks");
  ex.add("id", K::Str, "", "task id");
  ex.add("state", K::Str, "", "pending, failed or corrupt");
  ex.add("reason", K::Str, "", "failure or corruption reason");
  auto exclude = [&](const IndexTask& t, const std::string& state) {
    const std::size_t r = ex.rows;
    ex.resize(r + 1);
    ex.set_int("row", r, t.row);
    ex.set_str("id", r, t.id);
    ex.set_str("state", r, state);
    ex.set_str("reason", r, t.detail);
  };
  // (R, L*) super-groups of the done tasks, in order of R then L*; within one, n then row.
  std::vector<std::vector<const IndexTask*>> supers;
  for (const IndexTask& t : all) {
    if (t.state != "done") {
      exclude(t, t.state);
      continue;
    }
    std::vector<const IndexTask*>* s = nullptr;
    for (auto& c : supers)
      if (same(c.front()->R, t.R) && same(c.front()->Lstar, t.Lstar)) s = &c;
    if (!s) {
      supers.emplace_back();
      s = &supers.back();
    }
    s->push_back(&t);
  }
  std::sort(supers.begin(), supers.end(), [](const auto& a, const auto& b) {
    if (!same(a.front()->R, b.front()->R)) return a.front()->R < b.front()->R;
    return a.front()->Lstar < b.front()->Lstar;
  });
  Table tasks = group_table("tasks", "per finished task", true, false, p);
  Table gn = group_table("groups_n", "per (R, L*, n), pooled over seeds", false, true, p);
  Table gr = group_table("groups", "per (R, L*), pooled over seeds, at the paper's n when present", false, true, p);
  gr.add("n_series", K::I64, "1", "values of n with tasks at this (R, L*) (rows of groups_n)");
  gr.add("vp_n_chi2_dof", K::F64, "1",
         "n-independence of v_p: chi2/dof of the groups_n values about their weighted mean (NaN: one n)");
  gr.add("lambda_n_chi2_dof", K::F64, "1", "the same for lambda");
  std::vector<Unfitted> task_unfitted, gn_unfitted;  // per-task misses are expected (few rods): listed last
  for (auto& s : supers) {
    std::stable_sort(s.begin(), s.end(), [](const IndexTask* a, const IndexTask* b) {
      return a->n != b->n ? a->n < b->n : a->row < b->row;
    });
    std::vector<TaskResult> results;
    results.reserve(s.size());
    std::vector<Item> items;
    for (const IndexTask* t : s) results.push_back(load(*t));
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (results[i].rods.empty()) {
        exclude(*s[i], "done (no rods)");
        continue;
      }
      items.push_back(Item{s[i]->row, s[i]->id, &results[i]});
    }
    if (items.empty()) continue;
    std::vector<const Item*> ptrs;
    for (const Item& it : items) ptrs.push_back(&it);
    idx.tasks_used += static_cast<int>(items.size());
    append_groups(tasks, make_groups(ptrs, true, true), true, false, true, p, task_unfitted);
    const std::size_t gn0 = gn.rows;
    append_groups(gn, make_groups(ptrs, true, false), false, true, true, p, gn_unfitted);
    // groups: the tasks at the paper's n (its rule, n = "auto") when the (R, L*) has them, else
    // every n; an n series of the same (R, L*) is kept out of it and checked below.
    const int n_auto = auto_constituents(items.front().result->geometry.A);
    std::vector<const Item*> main;
    for (const Item* it : ptrs)
      if (it->result->geometry.n == n_auto) main.push_back(it);
    if (main.empty()) main = ptrs;
    const std::size_t gr0 = gr.rows;
    append_groups(gr, make_groups(main, false, false), false, true, false, p, idx.unfitted);
    // n-independence: chi2/dof of the per-n values about their weighted mean.
    auto consistency = [&](const char* val, const char* err) {
      const Column* v = gn.find(val);
      const Column* e = gn.find(err);
      double sw = 0, swx = 0;
      int k = 0;
      for (std::size_t r = gn0; r < gn.rows; ++r) {
        if (!std::isfinite(v->f[r]) || !(e->f[r] > 0)) continue;
        const double w = 1 / (e->f[r] * e->f[r]);
        sw += w;
        swx += w * v->f[r];
        ++k;
      }
      if (k < 2) return kNaN;
      const double mu = swx / sw;
      double chi2 = 0;
      for (std::size_t r = gn0; r < gn.rows; ++r) {
        if (!std::isfinite(v->f[r]) || !(e->f[r] > 0)) continue;
        chi2 += (v->f[r] - mu) * (v->f[r] - mu) / (e->f[r] * e->f[r]);
      }
      return chi2 / (k - 1);
    };
    gr.set_int("n_series", gr0, static_cast<std::int64_t>(gn.rows - gn0));
    gr.set("vp_n_chi2_dof", gr0, consistency("vp_V", "vp_err_V"));
    gr.set("lambda_n_chi2_dof", gr0, consistency("lambda_d_L", "lambda_err_d_L"));
  }
  idx.tasks_excluded = static_cast<int>(ex.rows);
  Table crit = critical_table(gr, p, idx.unfitted);
  idx.unfitted.insert(idx.unfitted.end(), gn_unfitted.begin(), gn_unfitted.end());
  idx.unfitted.insert(idx.unfitted.end(), task_unfitted.begin(), task_unfitted.end());
  idx.tables.push_back(std::move(tasks));
  idx.tables.push_back(std::move(gn));
  idx.tables.push_back(std::move(gr));
  idx.tables.push_back(std::move(crit));
  idx.tables.push_back(std::move(ex));
  Table un;
  un.name = "unfitted";
  un.description = "every quantity that could not be computed, with the reason (its value is NaN)";
  un.add("table", K::Str, "", "table of the quantity");
  un.add("key", K::Str, "", "row of that table (R, L*, n, seed)");
  un.add("quantity", K::Str, "", "the quantity");
  un.add("reason", K::Str, "", "why it is NaN");
  un.resize(idx.unfitted.size());
  for (std::size_t i = 0; i < idx.unfitted.size(); ++i) {
    un.set_str("table", i, idx.unfitted[i].table);
    un.set_str("key", i, idx.unfitted[i].key);
    un.set_str("quantity", i, idx.unfitted[i].quantity);
    un.set_str("reason", i, idx.unfitted[i].reason);
  }
  idx.tables.push_back(std::move(un));
  return idx;
}

}  // namespace rodperc::index

namespace rodperc::index {

StoreIndex build_index(const std::vector<TaskResult>& results, const IndexParams& p) {
  std::vector<IndexTask> tasks;
  for (std::size_t i = 0; i < results.size(); ++i) {
    IndexTask t;
    t.row = static_cast<int>(i);
    t.id = "task" + std::to_string(i);
    t.R = results[i].geometry.size_ratio;
    t.Lstar = results[i].geometry.Lstar;
    t.n = results[i].geometry.n;
    tasks.push_back(t);
  }
  return build_index(tasks, [&](const IndexTask& t) { return results[static_cast<std::size_t>(t.row)]; }, p);
}

}  // namespace rodperc::index
