#pragma once
// Trap detection of docs/physics.md section 6, fed once per time step with the rod's velocities.
//
// Stop: the mean |v_z| over a window of trap_window (1.2 T) is below the threshold. The mean is
// kept exactly as a ring of bin sums (bin = window / kBinsPerWindow), evaluated at bin ends;
// the trap time and depth are those at the start of the window.
// Confirm: from then on the whole motion (|v| and |omega| l/2) stays below the threshold at
// every step for confirm_window (5 T); only then is the rod frozen. If the window mean of |v_z|
// rises above the threshold first, the stop was false and is counted.
// A rod still stopped when the run ends counts as trapped (not frozen).
#include <array>
#include <cstdint>

namespace rodperc {

class TrapDetector {
 public:
  static constexpr int kBinsPerWindow = 24;

  enum class State : std::uint8_t { Moving, Stopped, Confirmed };

  // dt and windows in T, threshold in V.
  TrapDetector(double dt_T, double trap_window_T, double confirm_window_T, double threshold_V);

  // One step: time index `step` (t = step * dt after the step), z of the centre [d_L], |v_z|
  // [V]. While stopped, the caller also calls feed_motion before feed_vz of the same step.
  void feed_vz(std::int64_t step, double z_d_L, double abs_vz) {
    bin_sum_ += abs_vz;
    if (++bin_fill_ == bin_steps_) close_bin(step, z_d_L);
  }
  // |v| and |omega| l/2 [V]; only needed (and only evaluated by callers) while Stopped.
  void feed_motion(double speed, double spin_speed) {
    if (speed < threshold_ && spin_speed < threshold_) {
      if (++quiet_steps_ >= confirm_steps_) state_ = State::Confirmed;
    } else {
      quiet_steps_ = 0;
    }
  }

  // For callers that accumulate a stretch of steps themselves (never across a bin end):
  // steps left in the current bin, the running sum to add |v_z| to, and the step count.
  std::int64_t steps_to_bin_end() const { return bin_steps_ - bin_fill_; }
  double& bin_sum() { return bin_sum_; }
  void advance_within_bin(std::int64_t k) { bin_fill_ += static_cast<int>(k); }

  State state() const { return state_; }
  bool stopped_or_confirmed() const { return state_ != State::Moving; }
  // The window starts at the beginning of its first step.
  double stop_time_T() const { return static_cast<double>(stop_step_ - 1) * dt_; }
  double stop_depth_d_L() const { return -stop_z_; }
  std::int32_t false_stops() const { return false_stops_; }
  std::int64_t window_steps() const {
    return static_cast<std::int64_t>(bin_steps_) * kBinsPerWindow;
  }

 private:
  void close_bin(std::int64_t step, double z_d_L);

  double dt_, threshold_;
  int bin_steps_;
  std::int64_t confirm_steps_;
  State state_ = State::Moving;
  double bin_sum_ = 0;
  int bin_fill_ = 0;
  std::array<double, kBinsPerWindow> sums_{};
  std::array<double, kBinsPerWindow> z_start_{};  // z at the start of each bin
  std::array<std::int64_t, kBinsPerWindow> step_start_{};
  int bins_seen_ = 0;
  int head_ = 0;  // ring position of the oldest bin once full
  double next_bin_z_ = 0;
  std::int64_t next_bin_step_ = 0;
  bool have_start_ = false;
  std::int64_t stop_step_ = 0;
  double stop_z_ = 0;
  std::int64_t quiet_steps_ = 0;
  std::int32_t false_stops_ = 0;
};

}  // namespace rodperc
