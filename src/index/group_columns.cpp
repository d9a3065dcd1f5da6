#include <algorithm>

#include "index/group_rows.hpp"

namespace rodperc::index::detail {

using K = Column::Kind;

void add_group_columns(Table& t, bool per_task, bool curves, const IndexParams& p) {
  if (per_task) {
    t.add("row", K::I64, "1", "row of /tasks");
    t.add("id", K::Str, "", "task id");
  }
  t.add("R", K::F64, "1", "size ratio d_L / d_S");
  t.add("Lstar", K::F64, "1", "L* = l / d_L as /tasks/Lstar stores it (A / R to 12 digits)");
  t.add("A", K::F64, "1", "aspect ratio l / d_S");
  t.add("n", K::I64, "1", "constituent spheres (-1: several n pooled, see n_values)");
  t.add("mu", K::F64, "1", "sliding friction coefficient (0: frictionless)");
  t.add("n_values", K::Str, "", "the n of the pooled tasks, ';'-separated");
  if (per_task) t.add("seed", K::I64, "1", "seed of the rods' initial conditions");
  t.add("tasks", K::I64, "1", "tasks pooled");
  t.add("errors", K::Str, "",
        "what the *_err columns hold: within-bed only (one bed), or the larger of the within-bed "
        "error and the delete-one-bed jackknife over the beds (docs/index.md)");
  t.add("seeds", K::I64, "1", "distinct seeds pooled");
  t.add("task_rows", K::Str, "", "rows of /tasks pooled, ';'-separated");
  t.add("t_end_T", K::F64, "T", "shortest run of the pooled tasks");
  t.add("rods", K::I64, "1", "rods (N)");
  t.add("entered", K::I64, "1", "rods whose centre crossed z = 0");
  t.add("trapped", K::I64, "1", "rods trapped by the detector at the end of the run");
  t.add("trapped_fraction", K::F64, "1", "detector-trapped rods / N at the end of the run");
  t.add("trapped_fraction_err", K::F64, "1", "binomial standard error sqrt(f (1 - f) / N)");
  t.add("arrested", K::I64, "1",
        "arrested rods: trapped or caged (N_trap of the trapping analysis)");
  t.add("caged", K::I64, "1",
        "caged rods: at rest for rest_time at the end without meeting the trap criterion");
  t.add("unpaused", K::I64, "1", "rods that rested for rest_time and then descended further");
  t.add("arrested_fraction", K::F64, "1", "arrested rods / N at the end of the run");
  t.add("arrested_fraction_err", K::F64, "1", "binomial standard error");
  t.add("passing", K::I64, "1",
        "regime: 1 passing, 0 trapping, -1 undecided (rule: docs/index.md)");
  t.add("regime", K::Str, "", "passing, trapping or undecided");
  t.add("passing_paper", K::I64, "1",
        "the paper's regime rule: 1 when no rod arrested in the run, else 0");
  t.add("lambda_lo_d_L", K::F64, "d_L",
        "lower end of the exact 95% interval of lambda (exposure rule)");
  t.add("lambda_hi_d_L", K::F64, "d_L", "upper end (inf: no rod arrested)");
  t.add("depth_percolated_d_L", K::F64, "d_L", "D_perc: mean final depth of the rods not arrested");
  t.add("false_stops", K::I64, "1", "stops followed by motion, summed over rods");
  t.add("trap_depth_mean_d_L", K::F64, "d_L", "mean arrest depth of the arrested rods");
  t.add("trap_depth_max_d_L", K::F64, "d_L", "deepest arrest");
  t.add("lambda_d_L", K::F64, "d_L",
        "penetration length: least-squares fit of N_trap/N = 1 - exp(z/lambda), free rods censored "
        "(docs/index.md)");
  t.add("lambda_err_d_L", K::F64, "d_L",
        "standard error of lambda (covariance of the fit, scaled by chi2/dof when > 1)");
  t.add("lambda_chi2_dof", K::F64, "1", "chi2 / dof of the lambda fit");
  t.add("lambda_points", K::I64, "1", "depth points of the cumulative fraction fitted");
  t.add("lambda_trapped_in_range", K::I64, "1", "arrested rods in the fitted depth range");
  t.add("lambda_censored", K::I64, "1",
        "rods not arrested, censored inside the fitted range (at their final depth)");
  t.add("lambda_depth_max_d_L", K::F64, "d_L",
        "end of the fitted range (deepest arrest with min_at_risk rods at risk)");
  t.add("lambda_ml_d_L", K::F64, "d_L",
        "maximum-likelihood lambda (exponential, rods not arrested censored), a check");
  t.add("lambda_ml_err_d_L", K::F64, "d_L", "its standard error lambda_ml / sqrt(N_arrested)");
  t.add("lambda_reason", K::Str, "", "why lambda is NaN");
  t.add("lambda_paper_d_L", K::F64, "d_L",
        "the paper's estimator: unweighted least squares of N_trap/N over all N rods, free rods "
        "never counted (docs/index.md)");
  t.add("lambda_paper_err_d_L", K::F64, "d_L", "its standard error (residual variance)");
  t.add("lambda_paper_points", K::I64, "1", "trapped rods fitted by the paper's estimator");
  t.add("lambda_inst_d_L", K::F64, "d_L",
        "the paper's procedure to the letter: its estimator on the depths where its instantaneous "
        "criterion (|v_z| below the threshold, one sample) first fired");
  t.add("lambda_inst_err_d_L", K::F64, "d_L", "its standard error (residual variance)");
  t.add("inst_trapped", K::I64, "1",
        "rods the instantaneous criterion fired for (a bounce's turning point counts)");
  t.add("vp_V", K::F64, "V",
        "percolation velocity v_p~ = -slope of z_bar(tau), pooled over the tasks");
  t.add("vp_err_V", K::F64, "V", "standard error of v_p (jackknife over groups of rods)");
  t.add("vp_err_ols_V", K::F64, "V",
        "OLS standard error of the slope (underestimates: correlated points)");
  t.add("vp_points", K::I64, "1", "z_bar(tau) points fitted");
  t.add("vp_rods", K::I64, "1", "rods contributing to the fit");
  t.add("vp_intercept_d_L", K::F64, "d_L",
        "intercept of the fitted line z_bar = intercept - v_p tau");
  t.add("vp_tau_first_T", K::F64, "T", "first fitted tau");
  t.add("vp_tau_last_T", K::F64, "T", "last fitted tau");
  t.add("vp_reason", K::Str, "", "why v_p is NaN");
  t.add("vp_collapsed", K::F64, "1", "v_p~ / sqrt(R - R_p) (R_p: attribute R_p of /index)");
  t.add("vp_collapsed_err", K::F64, "1", "its standard error");
  t.add("vp_collapsed_reason", K::Str, "", "why vp_collapsed is NaN");
  t.add("perc_samples", K::I64, "1", "percolating samples");
  t.add("Z_mean_in_contact", K::F64, "1",
        "<Z> of percolating rods: Z_sum / samples_in_contact (the paper's)");
  t.add("Z_mean_in_contact_err", K::F64, "1",
        "its jackknife error over the pooled tasks (NaN with one task)");
  t.add("Z_mean", K::F64, "1", "Z_sum / samples (free flight included)");
  t.add("Krot_over_Ktra", K::F64, "1",
        "K_rot^rms / K_tra^rms of percolating rods, from the pooled moments");
  t.add("Krot_over_Ktra_err", K::F64, "1",
        "its jackknife error over the pooled tasks (NaN with one task)");
  t.add("Krot_reason", K::Str, "", "why Krot_over_Ktra is NaN");
  t.add("v_rms_V", K::F64, "V", "RMS of |v - <v>| over percolating samples");
  t.add("omega_rms_T", K::F64, "1/T", "RMS of |omega| over percolating samples");
  t.add("s_d_d_L", K::F64, "d_L",
        "stopping distance: height above the arrest point where the aligned mean speed, read from "
        "the arrest upward, is back at speed_fraction of the approach speed (docs/index.md)");
  t.add("s_d_err_d_L", K::F64, "d_L", "its jackknife error over groups of arrested rods");
  t.add("s_d_first_d_L", K::F64, "d_L",
        "the first crossing of the speed threshold below the approach range (the earlier "
        "definition, fooled by noise of the mean speed)");
  t.add("s_d_first_err_d_L", K::F64, "d_L", "its jackknife error");
  t.add("s_d_v_approach_V", K::F64, "V",
        "approach speed: slope of the aligned mean 2-5 d_L above the arrest point");
  t.add("s_d_dt_onset_T", K::F64, "T", "dt = t - t_arrest of the point that defines s_d");
  t.add("s_d_rods", K::I64, "1", "arrested rods aligned");
  t.add("s_d_reason", K::Str, "", "why s_d is NaN");
  t.add("s_d_model_d_L", K::F64, "d_L",
        "second estimate: departure of the aligned mean from a linear approach (model fit, "
        "docs/index.md)");
  t.add("s_d_model_err_d_L", K::F64, "d_L", "its jackknife error over groups of arrested rods");
  t.add("s_d_model_dt_depart_T", K::F64, "T",
        "-t_d: time before the arrest at which the mean leaves the linear approach");
  t.add("s_d_model_v_approach_V", K::F64, "V", "speed v of the linear approach (model fit)");
  t.add("s_d_model_exponent", K::F64, "1",
        "k: speed falls as (|dt|/t_d)^k during the deceleration");
  t.add("s_d_model_fit_from_T", K::F64, "T", "earliest fitted dt");
  t.add("s_d_model_rms_d_L", K::F64, "d_L", "RMS residual of the model fit");
  t.add("s_d_model_reason", K::Str, "", "why s_d_model is NaN");
  t.add("Z_trap_mean", K::F64, "1",
        "mean contact number Z of the arrested rods (trap, or run end if caged)");
  t.add("distinct_trap_mean", K::F64, "1",
        "mean number of distinct bed spheres touched by arrested rods");
  t.add("Z_trap_hist", K::I64, "1", "arrested rods with Z = 0 .. 16 contacts (16: 16 or more)",
        kMaxZ + 1);
  t.add("distinct_trap_hist", K::I64, "1", "arrested rods touching 0 .. 16 distinct bed spheres",
        kMaxZ + 1);
  t.add("theta_trap_hist", K::I64, "1",
        "arrested rods' axis polar angle, 5-degree bins over [0, 90]", kThetaBins);
  t.add("P_theta_trap", K::F64, "1", "P_r(theta)/sin(theta) of arrested rods (1: isotropic)",
        kThetaBins);
  t.add(
      "contact_trap_hist", K::I64, "1",
      "contact polar angle on the bed sphere of detector-trapped rods, 5-degree bins over [0, 180]",
      kContactAngleBins);
  t.add("P_c_trap", K::F64, "1", "P_c(theta)/sin(theta) of trapped rods' contacts (1/2: isotropic)",
        kContactAngleBins);
  t.add("theta_perc_hist", K::I64, "1",
        "percolating samples' axis polar angle, 5-degree bins over [0, 90]", kThetaBins);
  t.add("P_theta_perc", K::F64, "1", "P_r(theta)/sin(theta) of percolating rods (1: isotropic)",
        kThetaBins);
  t.add("vz_by_theta_V", K::F64, "V", "mean v_z of percolating samples per theta bin (NaN: empty)",
        kThetaBins);
  t.add("contact_perc_hist", K::I64, "1",
        "contact polar angle of percolating samples, 5-degree bins over [0, 180]",
        kContactAngleBins);
  t.add("P_c_perc", K::F64, "1",
        "P_c(theta)/sin(theta) of percolating rods' contacts (1/2: isotropic)", kContactAngleBins);
  if (curves) {
    const auto w1 = static_cast<std::size_t>(std::max(2, p.trapfrac_points));
    t.add("trapfrac_depth_d_L", K::F64, "d_L", "depth D (= -z) of the trapped-fraction curve", w1,
          "trapfrac");
    t.add("trapfrac", K::F64, "1", "N_trap(D) / N: rods arrested above depth D over all rods", w1,
          "trapfrac");
    t.add("trapfrac_km", K::F64, "1",
          "Kaplan-Meier arrested fraction (rods not arrested censored at their depth)", w1,
          "trapfrac");
    t.add("trapfrac_fit", K::F64, "1", "1 - exp(-D/lambda) at the fitted lambda (NaN: no fit)", w1,
          "trapfrac");
    const auto w2 = static_cast<std::size_t>(std::max(2, p.max_curve_points));
    t.add("zbar_tau_T", K::F64, "T", "time since entry tau (bin mean) of z_bar(tau)", w2, "zbar");
    t.add("zbar_d_L", K::F64, "d_L", "z_bar: mean height of the rods still percolating", w2,
          "zbar");
    t.add("zbar_sd_d_L", K::F64, "d_L", "standard deviation over those rods", w2, "zbar");
    t.add("zbar_rods", K::F64, "1", "rods in the bin", w2, "zbar");
    const auto w3 = w2;  // decimated like z_bar when longer
    t.add("stop_dt_T", K::F64, "T",
          "dt = t - t_arrest of the aligned trajectories (arrest sample at stop_speed_eps_d_L, as "
          "s_d)",
          w3, "stop");
    t.add("stop_dz_d_L", K::F64, "d_L", "mean dz = z - z_arrest over the arrested rods", w3,
          "stop");
    t.add("stop_sd_d_L", K::F64, "d_L", "standard deviation of dz (the 1 sigma band)", w3, "stop");
    t.add("stop_rods", K::F64, "1", "rods in the bin", w3, "stop");
    t.add("stop_speed_V", K::F64, "V",
          "speed of the aligned mean, -d(dz)/d(dt) smoothed over smooth_T (NaN: too few points)",
          w3, "stop");
  }
  if (!per_task)
    for (const auto& [value, err] : error_columns(t))
      t.add(err + "_within_bed", K::F64, t.find(err)->units,
            "within-bed error of " + value + " (the " + err + " of one bed's statistics)");
}

std::vector<std::pair<std::string, std::string>> error_columns(const Table& t) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Column& c : t.columns) {
    const std::size_t at = c.name.find("_err");
    if (c.kind != K::F64 || c.width != 1 || at == std::string::npos ||
        c.name.find("_within_bed") != std::string::npos)
      continue;
    const std::string value = c.name.substr(0, at) + c.name.substr(at + 4);
    const Column* v = t.find(value);
    if (v && v->kind == K::F64 && v->width == 1) out.emplace_back(value, c.name);
  }
  return out;
}

}  // namespace rodperc::index::detail
