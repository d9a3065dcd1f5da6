// The two clocks of a trap verdict, held to their own resolution: the trap detector freezes a
// rod only after a quiet pause of the whole confirmation window (a pause quiet for more than
// half the window but less than all of it is a false stop), and the arrest time is the first
// tick after the rod last left its final neighbourhood (within half a tick, so a result one
// tick late or early fails).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "dem/arrest_tracker.hpp"
#include "dem/trap_detector.hpp"

using namespace rodperc;

namespace {

constexpr double kDt = 1e-3;  // T
constexpr double kWindow = 1.2, kConfirm = 5.0, kThr = 2.2e-4;

struct Verdict {
  TrapDetector::State state = TrapDetector::State::Moving;
  int false_stops = 0;
  std::int64_t stopped_at = -1, confirmed_at = -1;  // steps
};

// The rod rests (v = 0) from t = 0, so the detector stops it at the end of the first window;
// it stays quiet for `quiet_T` after the stop, then moves at 50 thresholds until t_end.
Verdict pause_then_move(double quiet_T, double t_end) {
  TrapDetector td(kDt, kWindow, kConfirm, kThr);
  Verdict v;
  double z = 0;
  const auto n = static_cast<std::int64_t>(std::llround(t_end / kDt));
  for (std::int64_t s = 1; s <= n; ++s) {
    const bool moving = v.stopped_at >= 0 && static_cast<double>(s - v.stopped_at) * kDt > quiet_T;
    const double vz = moving ? -50 * kThr : 0.0;
    z += vz * kDt;
    if (td.state() == TrapDetector::State::Stopped) td.feed_motion(std::fabs(vz), 0.0);
    td.feed_vz(s, z, std::fabs(vz));
    if (v.stopped_at < 0 && td.state() == TrapDetector::State::Stopped) v.stopped_at = s;
    if (td.state() == TrapDetector::State::Confirmed) {
      v.confirmed_at = s;
      break;
    }
  }
  v.state = td.state();
  v.false_stops = td.false_stops();
  return v;
}

TEST(TrapWindow, APauseShorterThanTheConfirmationWindowIsAFalseStop) {
  for (const double frac : {0.55, 0.75, 0.95}) {
    SCOPED_TRACE("quiet for " + std::to_string(frac) + " of the confirmation window");
    const Verdict v = pause_then_move(frac * kConfirm, 20.0);
    ASSERT_GE(v.stopped_at, 0);
    EXPECT_NEAR(static_cast<double>(v.stopped_at) * kDt, kWindow, 2 * kDt);
    EXPECT_EQ(v.confirmed_at, -1);
    EXPECT_EQ(v.state, TrapDetector::State::Moving);
    EXPECT_EQ(v.false_stops, 1);
  }
}

TEST(TrapWindow, APauseOfTheWholeWindowIsConfirmedWhenTheWindowEnds) {
  const Verdict v = pause_then_move(1e9, 20.0);
  ASSERT_GE(v.stopped_at, 0);
  ASSERT_GE(v.confirmed_at, 0);
  EXPECT_EQ(v.state, TrapDetector::State::Confirmed);
  EXPECT_EQ(v.false_stops, 0);
  // Quiet steps are counted from the step after the stop: exactly the window's steps.
  EXPECT_EQ(v.confirmed_at - v.stopped_at, std::llround(kConfirm / kDt));
}

TEST(TrapWindow, TheStopIsDatedAtTheStartOfItsQuietWindow) {
  // Falling at 50 thresholds until t = 3 T (a bin end: bins are 50 steps), then at rest: the
  // first window whose mean is below the threshold is the 24 quiet bins from t = 3, so the
  // trap time is 3 T and its depth the depth at 3 T, to the step (a bin later is 0.05 T).
  TrapDetector td(kDt, kWindow, kConfirm, kThr);
  double z = -1.0;
  const double v = -50 * kThr;
  std::int64_t stopped_at = -1;
  for (std::int64_t s = 1; s <= 10000 && stopped_at < 0; ++s) {
    const double vz = s <= 3000 ? v : 0.0;
    z += vz * kDt;
    td.feed_vz(s, z, std::fabs(vz));
    if (td.state() != TrapDetector::State::Moving) stopped_at = s;
  }
  ASSERT_EQ(stopped_at, 3000 + 1200);
  EXPECT_NEAR(td.stop_time_T(), 3.0, 0.5 * kDt);
  EXPECT_NEAR(td.stop_depth_d_L(), 1.0 - 3000 * v * kDt, 1e-9);
}

// Feeds a centre moving at `speed` along axis `axis` until t_stop, then at rest until t_end,
// at 0.01 T ticks; returns the verdict.
ArrestResult creep_then_rest(int axis, double speed, double t_stop, double t_end) {
  constexpr double kTick = 0.01;
  ArrestTracker a(0.05, 10, 0.5);
  a.begin_rod();
  const int n = static_cast<int>(std::lround(t_end / kTick));
  for (int k = 0; k <= n; ++k) {
    const double t = k * kTick;
    double r[3] = {0.3, -0.2, -1.0};
    r[axis] -= speed * std::fmin(t, t_stop);
    a.record(t, r);
  }
  return a.finish();
}

TEST(ArrestTick, TheArrestIsTheFirstTickAfterTheLastOneOutsideEps) {
  constexpr double kTick = 0.01;
  // Down at 0.4 d_L/T until t = 10: farther than eps = 0.05 from the end before t = 9.875,
  // so the last tick outside is 9.87 and the arrest is the tick 9.88 (half a tick from the
  // crossing each side: a tick late or early is twice the tolerance away).
  const ArrestResult down = creep_then_rest(2, 0.4, 10.0, 20.0);
  EXPECT_NEAR(down.t_arrest_T, 9.88, 0.5 * kTick);
  EXPECT_NEAR(down.z_arrest_d_L, -1.0 - 0.4 * 9.88, 1e-9);
  EXPECT_NEAR(down.rest_T, 20.0 - 9.88, 0.5 * kTick);
  // Sideways at 0.3 d_L/T until t = 7: outside before 6.8333, arrest at the tick 6.84.
  const ArrestResult side = creep_then_rest(0, 0.3, 7.0, 15.0);
  EXPECT_NEAR(side.t_arrest_T, 6.84, 0.5 * kTick);
  EXPECT_NEAR(side.rest_T, 15.0 - 6.84, 0.5 * kTick);
}

}  // namespace
