// The trap detector on synthetic signals, and trapping in the pore of three touching spheres.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/percolation_run.hpp"
#include "dem/trap_detector.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;
using rodperc::testing::bed_of;

namespace {
constexpr double kDt = 1e-3;  // T
constexpr double kThr = 2.2e-4;

// Feeds v_z(t) (and |v| = |v_z|, no spin) for t_end; returns the detector.
template <class F>
TrapDetector feed(F vz_of_t, double t_end, double confirm = 5.0) {
  TrapDetector td(kDt, 1.2, confirm, kThr);
  double z = 0;
  const auto n = static_cast<std::int64_t>(t_end / kDt);
  for (std::int64_t s = 1; s <= n; ++s) {
    const double t = static_cast<double>(s) * kDt, vz = vz_of_t(t);
    z += vz * kDt;
    if (td.state() == TrapDetector::State::Stopped) td.feed_motion(std::fabs(vz), 0.0);
    td.feed_vz(s, z, std::fabs(vz));
    if (td.state() == TrapDetector::State::Confirmed) break;
  }
  return td;
}
}  // namespace

TEST(TrapDetector, NeverFiresAtABounceApex) {
  // A small bounce (apex speed 0, period 0.02 T): v_z crosses zero every bounce.
  const double v0 = 0.01;
  auto bounce = [&](double t) { return v0 - std::fmod(t, 2 * v0); };
  const TrapDetector td = feed(bounce, 30.0);
  EXPECT_EQ(td.state(), TrapDetector::State::Moving);
  EXPECT_EQ(td.false_stops(), 0);
}

TEST(TrapDetector, SlowCreepAboveThresholdIsNotATrap) {
  const TrapDetector td = feed([](double) { return -1.5 * kThr; }, 40.0);
  EXPECT_EQ(td.state(), TrapDetector::State::Moving);
}

TEST(TrapDetector, SlowCreepToRestIsCaughtAtTheWindowStart) {
  // v_z = -v0 exp(-t/tau): the window mean over [t, t+1.2] is below the threshold from
  // t* = tau ln(v0 tau (1 - e^{-1.2/tau}) / (1.2 thr)).
  const double v0 = 0.02, tau = 2.0;
  const TrapDetector td = feed([&](double t) { return -v0 * std::exp(-t / tau); }, 40.0);
  EXPECT_EQ(td.state(), TrapDetector::State::Confirmed);
  const double t_star = tau * std::log(v0 * tau * (1 - std::exp(-1.2 / tau)) / (1.2 * kThr));
  EXPECT_NEAR(td.stop_time_T(), t_star, 1.2 / TrapDetector::kBinsPerWindow + 2 * kDt);
  // Depth at the window start: -z(t*) = v0 tau (1 - e^{-t*/tau}).
  EXPECT_NEAR(td.stop_depth_d_L(), v0 * tau * (1 - std::exp(-t_star / tau)), 2e-4);
}

TEST(TrapDetector, APauseThatMovesOnIsAFalseStop) {
  // At rest for 3 T (past the window, short of the 5 T confirmation), then falls again.
  auto pause = [](double t) { return (t > 2 && t < 5) ? 0.0 : -0.05; };
  const TrapDetector td = feed(pause, 20.0);
  EXPECT_EQ(td.state(), TrapDetector::State::Moving);
  EXPECT_EQ(td.false_stops(), 1);
  // The same pause held longer than the confirmation window is a trap.
  auto stop = [](double t) { return t > 2 ? 0.0 : -0.05; };
  EXPECT_EQ(feed(stop, 20.0).state(), TrapDetector::State::Confirmed);
}

TEST(TrapDetector, WholeMotionMustBeQuietToConfirm) {
  // v_z = 0 but the rod slides sideways at 10 x threshold: stopped by the v_z window, never
  // confirmed (the caller feeds |v| = 10 thr).
  TrapDetector td(kDt, 1.2, 5.0, kThr);
  for (std::int64_t s = 1; s <= 20000; ++s) {
    if (td.state() == TrapDetector::State::Stopped) td.feed_motion(10 * kThr, 0.0);
    td.feed_vz(s, -3.0, 0.0);
  }
  EXPECT_EQ(td.state(), TrapDetector::State::Stopped);
}

namespace {
// Three touching bed spheres in a horizontal plane at z = -1, a sphere dropped on the axis.
TaskResult drop_in_triangle(double R) {
  const double rc = 1.0 / std::sqrt(3.0);  // circumradius of the unit triangle
  std::vector<std::array<double, 3>> c;
  for (int k = 0; k < 3; ++k) {
    const double a = std::numbers::pi / 2 + k * 2 * std::numbers::pi / 3;
    c.push_back({5 + rc * std::cos(a), 5 + rc * std::sin(a), -1.0});
  }
  const Bed bed = bed_of({10, 10, 10}, c);
  TaskInput in;
  in.size_ratio = R;
  in.A = 1;
  in.n = 1;
  in.run.n_rods = 1;
  // The pore's contact normals are nearly horizontal, so vertical bounces are barely damped
  // (effective restitution ~0.93): released just above the pore, it settles within ~15 T.
  in.run.t_end_T = 40.0;
  return run_task(bed, in, 0, -1, {}, [](std::int64_t) {
    RodState s;
    s.r[0] = 5;
    s.r[1] = 5;
    s.r[2] = -0.85;
    return s;
  });
}
}  // namespace

TEST(TrianglePore, SphereAtR63IsTrappedWithThreeContacts) {
  // Passes iff d_S < d_L (2/sqrt(3) - 1), i.e. R > 6.4641.
  const TaskResult r = drop_in_triangle(6.3);
  ASSERT_EQ(r.status, "done");
  ASSERT_EQ(r.rods.size(), 1u);
  EXPECT_EQ(r.rods[0].trapped, 1);
  EXPECT_EQ(r.rods[0].frozen, 1);
  EXPECT_EQ(r.rods[0].Z_trap, 3);
  EXPECT_EQ(r.rods[0].distinct_trap, 3);
  EXPECT_NEAR(r.rods[0].final_z_d_L, -1.0, 0.06);
  EXPECT_LT(r.steps,
            static_cast<std::int64_t>(39.0 / r.geometry.dt_T));  // frozen, not run to t_end
  EXPECT_EQ(r.trapped_count(), 1);
}

TEST(TrianglePore, SphereAtR66Passes) {
  const TaskResult r = drop_in_triangle(6.6);
  ASSERT_EQ(r.status, "done");
  EXPECT_EQ(r.rods[0].trapped, 0);
  EXPECT_LT(r.rods[0].final_z_d_L, -5.0);
}
