#pragma once
// Stopping distance s_d from the speed of the aligned mean trajectory (docs/index.md,
// "Stopping"), the index's primary estimate. The model fit of stopping.hpp is kept beside it as
// a second, labelled estimate.
//
// Alignment: each arrested rod's stored z samples are aligned at its own arrest sample, found
// from the samples with eps = stop_eps (0.02 d_L, tighter than the DEM's eps_arrest: the
// alignment point must be where the rod comes to rest, not where it first gets within
// 0.05 d_L): j_a = the first sample from which every later |z_j - z_last| <= eps. dt = t - t_a
// on the sample grid, dz = z - z(t_a). m(dt) = mean of dz over the rods, each rod from its
// entry + skip_after_entry on; bins holding fewer than max(min_rods_per_point,
// min_fraction x rods) rods are left out (far from the arrest only the long-followed rods
// remain).
//
// Speed: v(dt) = -dm/d(dt), the OLS slope of m over a window of +-smooth_T/2 around dt. The
// approach speed v_app is the OLS slope of m(dt) over the points with approach_lo <= m <=
// approach_hi (2 to 5 d_L above the arrest point: far above the deceleration, which starts
// below about 1 d_L). s_d is the height m(dt) at the first point, going from the approach
// range towards the arrest, where v(dt) < speed_fraction x v_app (0.85: "the speed has fallen
// 15% below the approach speed"). The deceleration is gradual (no kink), so s_d depends on the
// fraction; it is named and recorded. Error: delete-one-group jackknife over the rods.
//
// Which crossing: the mean of a few hundred rods is noisy, and a dip of its speed far above the
// deceleration crosses the threshold too (1.2-2 d_L on unseen beds at L* = 0.86 and 1, with
// errors up to 1.2 d_L). s_d is therefore read from the arrest upward: the last crossing, the
// height where the speed is back at the threshold for good (s_d_d_L). The first crossing read
// from the approach range down, the earlier definition, is kept beside it (s_d_first_d_L).
#include <string>
#include <vector>

#include "dem/task.hpp"

namespace rodperc::index {

struct StoppingSpeedParams {
  double stop_eps_d_L = 0.02;
  double speed_fraction = 0.85;
  double approach_lo_d_L = 2.0;
  double approach_hi_d_L = 5.0;
  double smooth_T = 1.0;
  double before_T = 80.0;  // aligned curve from dt = -before_T to 0
  double skip_after_entry_T = 2.0;
  double min_fraction = 0.25;
  int min_rods_per_point = 3;
  int min_rods = 5;
  int min_approach_points = 5;
  int jackknife_groups = 10;
};

struct StoppingSpeedCurve {
  std::vector<double> dt_T, dz_mean_d_L, dz_sd_d_L, speed_V;
  std::vector<int> rods;
};

struct StoppingSpeedFit {
  bool ok = false;
  std::string reason;
  double s_d_d_L = 0, s_d_err_d_L = 0;  // the last crossing; NaN when !ok
  // The first crossing below the approach range (NaN when there is none).
  double s_d_first_d_L = 0, s_d_first_err_d_L = 0;
  double v_approach_V = 0;
  double dt_onset_T = 0;  // dt of the point that defines s_d
  int approach_points = 0;
  int rods = 0;  // arrested rods aligned
  int jackknife_groups = 0;
};

// First sample index from which every later sample is within eps of the last one (z only).
int arrest_sample(const float* z, int n_samples, double eps_d_L);

StoppingSpeedFit stopping_distance_speed(const std::vector<const TaskResult*>& tasks,
                                         const StoppingSpeedParams& p = {},
                                         StoppingSpeedCurve* curve = nullptr);

}  // namespace rodperc::index
