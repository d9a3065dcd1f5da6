#pragma once
// Percolation velocity v_p from trajectories (docs/physics.md section 8), of one task or pooled
// over several (the seeds of one (R, L*), or of one (R, L*, n)).
//
// z_bar(tau) is the mean centre height of the rods still percolating at time tau after their
// own entry (tau = t - entry_time): a rod counts from its entry (its centre crossed z = 0) until
// its arrest (rods/arrest_time_T, if it is arrested: trapped or caged; else to the end of the
// run). Not the trap time: a trapped rod rocks in place for 10-20 T before the detector fires,
// and counting it there flattens z_bar more the smoother the rod, which made v_p depend on n.
// Samples are grouped on the sample grid of tau (bin k holds tau in [(k - 1/2) dt_s,
// (k + 1/2) dt_s), dt_s the sample interval of the first task); z_bar and tau_bar are the means
// of each bin. Only bins holding at least max(min_rods_per_point, min_rod_fraction x entered
// rods) enter the start search and the fit. The fit starts past the entry transient, at the first
// bin with tau_bar >= skip_after_entry_T and z_bar < -min_depth_d_L (a cut on the bin's mean over
// all its rods, not on single samples: a per-sample depth cut would keep only the faster rods at
// early tau and bias v_p low), and v_p = -slope of the ordinary least-squares line through
// (tau_bar, z_bar) from there on, in units of V = sqrt(g d_L). Pooling puts every rod of every task
// into the same bins.
//
// Errors: neighbouring points of z_bar share rods, so the OLS standard error of the slope
// (vp_err_ols_V) underestimates the scatter. The stated error vp_err_V is a delete-one-group
// jackknife over the rods (rods dealt round-robin into jackknife_groups groups; each group is
// left out in turn and the line refitted), which accounts for that correlation; it falls back
// to the OLS error when fewer than 2 groups give a fit (then vp_err_is_ols is true).
// Physics-only: no HDF5, no MPI.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/percolation_run.hpp"
#include "dem/task.hpp"

namespace rodperc {

// TaskSampling / task_sampling: dem/percolation_run.hpp (run_task's own sampling).

struct PercolationVelocityParams {
  double skip_after_entry_T = 2.0;  // entry transient left out of the fit
  double min_depth_d_L = 1.0;       // centre below z = -this
  int min_rods_per_point = 3;       // z_bar(tau) points averaging fewer rods are left out ...
  double min_rod_fraction =
      0.10;            // ... and so are those holding less than this share of the entered rods
  int min_points = 5;  // fewer fit points: no fit
  int jackknife_groups = 20;  // groups of rods for the error (at most one per rod)
};

struct PercolationVelocity {
  bool ok = false;
  std::string reason;       // why there is no fit (ok == false)
  double vp_V = 0;          // -slope [V]
  double vp_err_V = 0;      // stated standard error of v_p [V]: jackknife (see above)
  double vp_err_ols_V = 0;  // OLS standard error of the slope [V] (too small; for reference)
  bool vp_err_is_ols = false;
  int jackknife_groups = 0;  // groups that gave a leave-one-out fit
  double intercept_d_L = 0;
  int points = 0;  // (tau_bar, z_bar) points in the fit
  int rods = 0;    // rods contributing at least one sample
  int tasks = 0;   // tasks pooled
  int min_rods_in_bin =
      0;  // the bin threshold used: max(min_rods_per_point, min_rod_fraction x entered)
  double tau_first_T = 0, tau_last_T = 0;  // fitted range of tau
};

// z_bar(tau) for plotting: the same bins from tau = 0 (the entry) on, the transient included;
// bins with fewer than min_rods_per_point rods are left out. sd is the standard deviation over
// the rods of the bin.
struct ZbarCurve {
  std::vector<double> tau_T, z_mean_d_L, z_sd_d_L;
  std::vector<int> rods;
};

// The smallest bin that enters the fit when `entered` rods entered the bed.
int min_rods_in_bin(const PercolationVelocityParams& p, int entered);

PercolationVelocity percolation_velocity(const TaskResult& res,
                                         const PercolationVelocityParams& p = {});
// Pooled over tasks (null pointers are skipped). `curve`, when given, receives z_bar(tau).
PercolationVelocity percolation_velocity(const std::vector<const TaskResult*>& tasks,
                                         const PercolationVelocityParams& p = {},
                                         ZbarCurve* curve = nullptr);

}  // namespace rodperc
