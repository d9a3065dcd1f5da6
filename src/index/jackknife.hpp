#pragma once
// The delete-one-group jackknife standard error, shared by every index estimate that states one
// (v_p, s_d, s_d_model, <Z>, K_rot/K_tra): from the G leave-one-out values x_g,
// sigma = sqrt((G - 1)/G * sum_g (x_g - mean)^2). Non-finite values (a leave-one-out fit that
// failed) are left out; fewer than two usable values give NaN.
#include <cmath>
#include <limits>
#include <vector>

namespace rodperc::index {

inline double jackknife_error(const std::vector<double>& leave_one_out) {
  double mu = 0;
  int n = 0;
  for (double x : leave_one_out)
    if (std::isfinite(x)) {
      mu += x;
      ++n;
    }
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  mu /= static_cast<double>(n);
  double ss = 0;
  for (double x : leave_one_out)
    if (std::isfinite(x)) ss += (x - mu) * (x - mu);
  const double g = static_cast<double>(n);
  return std::sqrt((g - 1) / g * ss);
}

}  // namespace rodperc::index
