#include "dem/trap_detector.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace rodperc {

TrapDetector::TrapDetector(double dt_T, double trap_window_T, double confirm_window_T,
                           double threshold_V)
    : dt_(dt_T), threshold_(threshold_V) {
  if (!(dt_T > 0) || !(trap_window_T > 0) || !(confirm_window_T >= 0) || !(threshold_V > 0))
    throw InputError(
        "trap detector: dt, trap_window_T and threshold must be > 0, confirm_window_T >= 0");
  bin_steps_ = std::max(1, static_cast<int>(std::lround(trap_window_T / dt_T / kBinsPerWindow)));
  confirm_steps_ = std::max<std::int64_t>(1, std::llround(confirm_window_T / dt_T));
}

void TrapDetector::close_bin(std::int64_t step, double z_d_L) {
  // The bin that just closed started at next_bin_step_ with z = next_bin_z_ (recorded when the
  // previous bin closed; the very first bin starts at the first step fed).
  const int slot = bins_seen_ < kBinsPerWindow ? bins_seen_ : head_;
  sums_[slot] = bin_sum_;
  if (!have_start_) {
    // Unknown z at the very start: take the first bin end's z; it only matters for a rod that
    // is at rest from step 0.
    next_bin_z_ = z_d_L;
    next_bin_step_ = step + 1 - bin_steps_;
    have_start_ = true;
  }
  z_start_[slot] = next_bin_z_;
  step_start_[slot] = next_bin_step_;
  if (bins_seen_ < kBinsPerWindow) {
    ++bins_seen_;
  } else {
    head_ = (head_ + 1) % kBinsPerWindow;
  }
  next_bin_z_ = z_d_L;
  next_bin_step_ = step + 1;
  bin_sum_ = 0;
  bin_fill_ = 0;
  if (bins_seen_ < kBinsPerWindow || state_ == State::Confirmed) return;

  double total = 0;
  for (double s : sums_) total += s;
  const double mean = total / static_cast<double>(bin_steps_ * kBinsPerWindow);
  const bool below = mean < threshold_;
  if (state_ == State::Moving && below) {
    state_ = State::Stopped;
    const int oldest = head_;  // after the advance, head_ is the oldest bin of the window
    stop_step_ = step_start_[oldest];
    stop_z_ = z_start_[oldest];
    quiet_steps_ = 0;
  } else if (state_ == State::Stopped && !below) {
    state_ = State::Moving;
    ++false_stops_;
    quiet_steps_ = 0;
  }
}

}  // namespace rodperc
