#pragma once
// Percolation velocity v_p of one task from its trajectories (physics.md section 8).
//
// z_bar(tau) is the mean centre height of the rods still percolating at time tau after their
// own entry (tau = t - entry_time): a rod counts from its entry (its centre crossed z = 0) until
// its trap time (or the end of the run if never trapped), and only once it is past the entry
// transient: tau >= skip_after_entry_T and its centre below z = -min_depth_d_L. Samples are
// grouped on the sample grid of tau (bin k holds tau in [(k - 1/2) dt_s, (k + 1/2) dt_s)),
// z_bar and tau_bar are the means of each bin holding at least min_rods_per_point rods, and
// v_p = -slope of the ordinary least-squares line through (tau_bar, z_bar), in units of
// V = sqrt(g d_L). Its standard error is the OLS one (residual variance / S_xx); neighbouring
// points of z_bar share rods, so it underestimates the true scatter between seeds.
// Physics-only: no HDF5, no MPI.
#include <cstdint>
#include <string>

#include "dem/task.hpp"

namespace rodperc {

// Time sampling of a task, as run_task does it (the store sizes its trajectories with it).
struct TaskSampling {
  std::int64_t n_steps = 0;       // ceil(t_end / dt)
  std::int64_t sample_steps = 1;  // steps between samples: max(1, round(sample_dt / dt))
  int n_samples = 0;              // samples per rod, t = 0 included
  double interval_T = 0;          // sample_steps * dt
};
TaskSampling task_sampling(const RunParams& run, const RodGeometry& geom);

struct PercolationVelocityParams {
  double skip_after_entry_T = 2.0;  // entry transient left out of the fit
  double min_depth_d_L = 1.0;       // centre below z = -this
  int min_rods_per_point = 3;       // z_bar(tau) points averaging fewer rods are left out
  int min_points = 5;               // fewer fit points: no fit
};

struct PercolationVelocity {
  bool ok = false;
  std::string reason;    // why there is no fit (ok == false)
  double vp_V = 0;       // -slope [V]
  double vp_err_V = 0;   // standard error of the slope [V]
  double intercept_d_L = 0;
  int points = 0;        // (tau_bar, z_bar) points in the fit
  int rods = 0;          // rods contributing at least one sample
  double tau_first_T = 0, tau_last_T = 0;  // fitted range of tau
};

PercolationVelocity percolation_velocity(const TaskResult& res,
                                         const PercolationVelocityParams& p = {});

}  // namespace rodperc
