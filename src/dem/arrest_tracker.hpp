#pragma once
// The physical stop of one rod (docs/physics.md section 8), as opposed to the trap detector's
// verdict: t_arrest is the earliest time after which the centre never again moves more than
// eps_arrest from its final position. The final position is known only when the rod's
// integration ends, so the centre is recorded at fixed ticks (every arrest_resolution, a few
// hundred steps, independent of the stored trajectory's sample interval) and scanned back
// from the end. Resolution: t_arrest is the first tick after the last tick farther than eps
// from the final position, so it is exact to one tick; an excursion that starts and ends
// between two ticks is missed only if it is shorter than |v| x tick (1e-4 d_L for a rod
// rocking at 1e-2 V with 0.01 T ticks, far below eps = 0.05 d_L).
//
// Memory: 32 bytes per tick, reused from rod to rod (t_end / arrest_resolution ticks: 640 kB
// for 200 T at 0.01 T). No allocation per step once the first rod has run.
#include <cstdint>
#include <vector>

namespace rodperc {

struct ArrestResult {
  double t_arrest_T = 0;    // first tick from which every later position is within eps of the last
  double z_arrest_d_L = 0;  // z at that tick
  double rest_T = 0;        // t_last - t_arrest: how long the rod has been at rest at the end
  bool unpaused = false;    // rested >= rest_time somewhere, then descended > unpause_descent
};

class ArrestTracker {
 public:
  ArrestTracker(double eps_d_L, double rest_time_T, double unpause_descent_d_L)
      : eps2_(eps_d_L * eps_d_L), rest_T_(rest_time_T), descent_(unpause_descent_d_L) {}

  void begin_rod() { ticks_.clear(); }
  // Centre (unwrapped) at time t [T]; times must increase.
  void record(double t_T, const double r[3]) { ticks_.push_back(Tick{t_T, r[0], r[1], r[2]}); }
  double last_time_T() const { return ticks_.empty() ? -1.0 : ticks_.back().t; }

  // Scans the rod's ticks; the last one recorded is the final position. No ticks: all zero.
  ArrestResult finish();

  static constexpr std::size_t kBytesPerTick = 32;

 private:
  struct Tick {
    double t, x, y, z;
  };
  double dist2(const Tick& a, const Tick& b) const {
    const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
  }
  bool find_unpause();

  double eps2_, rest_T_, descent_;
  std::vector<Tick> ticks_;
  std::vector<double> suffix_min_z_;
};

}  // namespace rodperc
