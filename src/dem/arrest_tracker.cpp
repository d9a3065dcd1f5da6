#include "dem/arrest_tracker.hpp"

#include <algorithm>

namespace rodperc {

ArrestResult ArrestTracker::finish() {
  ArrestResult out;
  if (ticks_.empty()) return out;
  const Tick& fin = ticks_.back();
  // The last tick farther than eps from the final position; the arrest is the tick after it.
  std::size_t first_at_rest = 0;
  for (std::size_t i = ticks_.size(); i-- > 0;) {
    if (dist2(ticks_[i], fin) > eps2_) {
      first_at_rest = i + 1;
      break;
    }
  }
  const Tick& a = ticks_[first_at_rest];
  out.t_arrest_T = a.t;
  out.z_arrest_d_L = a.z;
  out.rest_T = fin.t - a.t;
  out.unpaused = find_unpause();
  return out;
}

// A pause: a run of ticks all within eps of the run's first tick (the anchor) lasting at least
// rest_time. Unpaused: some later position lies more than `descent` below the anchor.
bool ArrestTracker::find_unpause() {
  const std::size_t n = ticks_.size();
  suffix_min_z_.resize(n);
  double m = ticks_.back().z;
  for (std::size_t i = n; i-- > 0;) {
    m = std::min(m, ticks_[i].z);
    suffix_min_z_[i] = m;
  }
  std::size_t anchor = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    const bool left = i == n || dist2(ticks_[i], ticks_[anchor]) > eps2_;
    if (!left) continue;
    const double stay = ticks_[i - 1].t - ticks_[anchor].t;
    if (i < n && stay >= rest_T_ && suffix_min_z_[i] < ticks_[anchor].z - descent_) return true;
    anchor = i;
  }
  return false;
}

}  // namespace rodperc
