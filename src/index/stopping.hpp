#pragma once
// Stopping distance s_d (docs/physics.md section 8; docs/index.md has the definition in full).
//
// The index's second, labelled estimate ("model"); the primary one is stopping_speed.hpp.
// Every arrested rod's trajectory is aligned at its arrest: dt = t - t_arrest (on the sample
// grid: sample j of a rod arrested at t_a has dt = (j - round(t_a / dt_s)) dt_s) and
// dz = z + arrest_depth (rods/arrest_time_T and arrest_depth_d_L), so that every rod passes
// through (dt, dz) = (0, 0). (Aligned at the detector's trap time instead, the 10-20 T a
// trapped rod rocks in place before detection would fill the fit window with rest.) Samples before
// the rod's entry plus skip_after_entry_T are left out (the free fall above the bed and the entry
// are not the approach). m(dt) is the mean of dz over the rods at dt, sd(dt) their standard
// deviation, n(dt) their number.
//
// The fit covers dt in [-before_T, 0], bins holding at least max(min_rods_per_point,
// fit_min_fraction * rods) rods (far from the trap only the rods followed long enough
// remain). Model: a linear approach at speed v that turns, at dt = -t_d, into a deceleration
// whose speed falls as a power of the time left, reaching 0 at the trap point, with value and
// speed continuous at -t_d:
//   m(dt) = s_d + v (|dt| - t_d)          for |dt| >= t_d   (the linear approach)
//   m(dt) = s_d (|dt| / t_d)^(k + 1)      for |dt| <  t_d   (speed v (|dt|/t_d)^k)
// with s_d = v t_d / (k + 1): the stopping distance is the height above the trap point at
// which the mean trajectory departs from the linear approach. Unweighted least squares
// (Levenberg-Marquardt) in (v, t_d, k), k in (-0.9, 20]. Refused (NaN with the reason): too
// few rods or points, t_d below two samples (no deceleration resolved), or less than
// fit_window_T of linear approach before -t_d. The stated error is a delete-one-group
// jackknife over the rods (the points of m share rods, so the LM covariance is too small).
#include <string>
#include <vector>

#include "dem/task.hpp"

namespace rodperc::index {

struct StoppingParams {
  double before_T = 30;  // aligned curve from dt = -before_T ...
  double after_T = 5;    // ... to dt = +after_T (shown, not fitted)
  double skip_after_entry_T = 2.0;
  double fit_window_T = 3;         // linear approach needed before the departure
  double fit_min_fraction = 0.25;  // of the aligned rods, in every fitted bin
  int min_rods = 5;                // trapped rods needed
  int min_rods_per_point = 3;
  int min_fit_points = 10;
  int jackknife_groups = 10;
};

struct StoppingCurve {
  std::vector<double> dt_T, dz_mean_d_L, dz_sd_d_L;
  std::vector<int> rods;
};

struct StoppingFit {
  bool ok = false;
  std::string reason;
  double s_d_d_L = 0, s_d_err_d_L = 0;  // NaN when !ok
  double dt_depart_T = 0;               // -t_d
  double v_approach_V = 0;              // v
  double exponent = 0;                  // k
  double fit_from_T = 0;                // first fitted dt
  double rms_d_L = 0;                   // RMS residual of the fit
  int points = 0;
  int rods = 0;  // arrested rods aligned
  int jackknife_groups = 0;
};

// The model m(dt) above, for plotting and tests.
double stopping_model(double dt_T, double v_V, double t_d_T, double k);

// Pooled over tasks (null pointers skipped). `curve` receives m(dt), sd(dt), n(dt).
StoppingFit stopping_distance(const std::vector<const TaskResult*>& tasks,
                              const StoppingParams& p = {}, StoppingCurve* curve = nullptr);

}  // namespace rodperc::index
