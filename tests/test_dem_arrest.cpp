// Arrest (docs/physics.md section 8): the tracker on constructed trajectories, the percolating
// sampler's cut at the arrest, and both inside a real task.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "bed/bed_protocol.hpp"
#include "dem/arrest_tracker.hpp"
#include "dem/percolating_sampler.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_integrator.hpp"

using namespace rodperc;

namespace {
constexpr double kTick = 0.01;

// Feeds z(t) (x = y = 0) at 0.01 T ticks up to t_end and returns the tracker's verdict.
ArrestResult track(const std::function<double(double)>& z, double t_end, double eps = 0.05,
                   double rest = 10, double descent = 0.5) {
  ArrestTracker a(eps, rest, descent);
  a.begin_rod();
  const int n = static_cast<int>(std::lround(t_end / kTick));
  for (int k = 0; k <= n; ++k) {
    const double t = k * kTick;
    const double r[3] = {0.0, 0.0, z(t)};
    a.record(t, r);
  }
  return a.finish();
}
}  // namespace

TEST(ArrestTracker, CreepToRestArrestsWhereItLastLeftTheFinalNeighbourhood) {
  // Creeps down at 0.01 d_L/T until t = 50, then rests: the centre is last farther than
  // 0.05 d_L from its final position at t = 45.
  const ArrestResult r = track([](double t) { return -2.0 - 0.01 * std::fmin(t, 50.0); }, 80);
  EXPECT_NEAR(r.t_arrest_T, 45.0, 1.5 * kTick);
  EXPECT_NEAR(r.z_arrest_d_L, -2.45, 1e-3);
  EXPECT_NEAR(r.rest_T, 35.0, 1.5 * kTick);
  EXPECT_FALSE(r.unpaused);
}

TEST(ArrestTracker, APauseFollowedByMoreDescentIsUnpausedAndArrestsAtTheEnd) {
  // At rest at z = -1 from 5 to 25 T, then down to -3 by 30 T, at rest until 45 T.
  auto z = [](double t) {
    if (t < 5) return -0.2 * t;
    if (t < 25) return -1.0;
    if (t < 30) return -1.0 - 0.4 * (t - 25);
    return -3.0;
  };
  const ArrestResult r = track(z, 45);
  EXPECT_NEAR(r.t_arrest_T, 30.0 - 0.05 / 0.4, 1.5 * kTick);
  EXPECT_TRUE(r.unpaused);
  // The same pause but only 0.3 d_L of further descent: not unpaused.
  auto z2 = [](double t) {
    return t < 25 ? std::fmax(-0.2 * t, -1.0) : -1.0 - 0.3 * std::fmin(1.0, (t - 25) / 5);
  };
  EXPECT_FALSE(track(z2, 45).unpaused);
  // A pause shorter than rest_time: not unpaused either.
  auto z3 = [](double t) {
    return t < 5 ? -0.2 * t : (t < 10 ? -1.0 : -1.0 - 0.4 * std::fmin(5.0, t - 10));
  };
  EXPECT_FALSE(track(z3, 45).unpaused);
}

TEST(ArrestTracker, ARodRockingInItsCageIsAtRestFromItsArrival) {
  // Falls to z = -2 by t = 10, then slides back and forth 6e-3 d_L at 4 reversals per T, as
  // frictionless rods do in a cage: the window criterion never holds (mean |v_z| ~ 0.1 V),
  // but the centre never leaves 0.05 d_L of its final position.
  auto z = [](double t) {
    return t < 10 ? -0.2 * t : -2.0 + 6e-3 * std::sin(2 * M_PI * 2 * (t - 10));
  };
  const ArrestResult r = track(z, 60);
  EXPECT_NEAR(r.t_arrest_T, 10.0 - (0.05 - 6e-3) / 0.2, 0.06);
  EXPECT_GT(r.rest_T, 49.5);
  EXPECT_FALSE(r.unpaused);
}

TEST(ArrestTracker, ARodStillFallingAtTheEndArrestsOnlyAtTheLastEps) {
  const ArrestResult r = track([](double t) { return -0.2 * t; }, 30);
  EXPECT_NEAR(r.t_arrest_T, 30.0 - 0.05 / 0.2, 1.5 * kTick);
  EXPECT_LT(r.rest_T, 0.3);
}

TEST(ArrestTracker, SidewaysMotionCountsToo) {
  // z constant, but the centre slides 1 d_L sideways until t = 20: arrest at the end of the slide.
  ArrestTracker a(0.05, 10, 0.5);
  a.begin_rod();
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * kTick;
    const double r[3] = {0.05 * std::fmin(t, 20.0), 0.0, -3.0};
    a.record(t, r);
  }
  EXPECT_NEAR(a.finish().t_arrest_T, 19.0, 1.5 * kTick);
}

TEST(PercolatingSampler, SamplesAtOrAfterTheArrestAreNotCounted) {
  // The sampler is fed by hand (no contacts: the rod is far from the bed's one sphere).
  Bed bed;
  bed.box = {5, 5, 5};
  bed.x = {2.5};
  bed.y = {2.5};
  bed.z = {-0.5};
  bed.d = {1.0};
  bed.id = "one";
  const BedImageGrid grid(bed);
  const RodGeometry g = RodGeometry::from_A(7, 3.01, 5, Material{});
  RodIntegrator integ(grid, g, make_dynamics(g, Material{}, false, 0.08, 0.5));
  PercolatingSampler ps(g.I_perp_m_L_d_L2, 8);
  ps.begin_rod();
  RodState s;
  s.r[0] = 0.2;
  s.r[1] = 0.2;
  s.r[2] = -3;
  s.u[2] = 1;
  for (int j = 0; j < 20; ++j) {
    s.v[2] = -0.1 - 0.01 * j;
    s.w[0] = 0.5;
    ps.add(0.5 * j, s, 30.0, integ.view());
  }
  PercolatingStats all, cut;
  std::vector<float> pts;
  ps.commit_before(1e9, 1, 0, all, pts);
  ps.commit_before(5.0, 1, 0, cut, pts);  // samples at t = 0, 0.5, ..., 4.5
  EXPECT_EQ(all.samples, 20);
  EXPECT_EQ(cut.samples, 10);
  double vz = 0;
  for (int j = 0; j < 10; ++j) vz += -0.1 - 0.01 * j;
  EXPECT_DOUBLE_EQ(cut.v_sum[2], vz);
  EXPECT_EQ(cut.theta_hist[6], 10);  // 30 deg: the 30-35 bin
  EXPECT_DOUBLE_EQ(cut.omega2_sum, 10 * 0.25);
}

namespace {
const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 300, Material{});
  return bed;
}
// Long smooth rods: most trap, a few rock in a cage for the rest of the run.
const TaskResult& long_rods() {
  static const TaskResult r = [] {
    TaskInput in;
    in.size_ratio = 7;
    in.A = 7;
    in.n = 15;
    in.seed = 5;
    in.run.n_rods = 40;
    in.run.t_end_T = 45;
    return run_task(small_bed(), in);
  }();
  return r;
}
}  // namespace

TEST(PercolationRunArrest, TrappedRodsArrestBeforeTheDetectorAndCagedRodsAreFound) {
  const TaskResult& r = long_rods();
  ASSERT_EQ(r.status, "done") << r.failure_reason;
  int trapped = 0, caged = 0;
  for (const RodResult& rr : r.rods) {
    EXPECT_EQ(rr.arrested, rr.trapped || rr.caged);
    EXPECT_FALSE(rr.trapped && rr.caged);
    if (rr.trapped) {
      ++trapped;
      EXPECT_LE(rr.arrest_time_T, rr.trap_time_T + 1e-9);
      EXPECT_NEAR(rr.arrest_depth_d_L, -rr.final_z_d_L, 0.05 + 1e-9);
    }
    if (rr.caged) {
      ++caged;
      // At rest for rest_time at the end, but not detected: it rocks.
      EXPECT_LE(rr.arrest_time_T, r.t_reached_T - r.input.run.rest_time_T + 1e-9);
      EXPECT_NEAR(rr.arrest_depth_d_L, -rr.final_z_d_L, 0.05 + 1e-9);
      EXPECT_GE(rr.Z_end, 1);  // held by contacts (a rocking rod may lose one for a moment)
    }
    if (!rr.arrested) EXPECT_GT(rr.arrest_time_T, r.t_reached_T - r.input.run.rest_time_T);
  }
  EXPECT_GT(trapped, 10);
  EXPECT_GE(caged, 1);
  EXPECT_EQ(r.arrested_count(), trapped + caged);
}

TEST(PercolationRunArrest, PercolatingSamplesEndAtTheArrest) {
  // Recount the percolating samples from the stored trajectories: z below -d_L, |v_z| above
  // the threshold, before the arrest. Samples after the arrest (rods rocking in place) would
  // otherwise be counted: there are some.
  const TaskResult& r = long_rods();
  const TaskSampling s = task_sampling(r.input.run, r.geometry);
  std::int64_t before = 0, after = 0, of_paused_rods = 0;
  for (std::size_t i = 0; i < r.rods.size(); ++i) {
    const RodResult& rr = r.rods[i];
    for (int j = 0; j < s.n_samples; ++j) {
      const double t = j * s.interval_T;
      const float z = r.traj_z_d_L[i * s.n_samples + j], vz = r.traj_vz_V[i * s.n_samples + j];
      if (!(z < -r.input.run.percolating_depth_d_L && std::fabs(vz) > r.input.run.percolating_vz_V))
        continue;
      if (rr.trapped && t >= rr.trap_time_T) continue;  // the detector's window: never counted
      if (t < rr.arrest_time_T) {
        ++before;
        of_paused_rods += rr.false_stops > 0;
      } else {
        ++after;
      }
    }
  }
  EXPECT_GT(after, 0);
  EXPECT_LE(r.perc.samples, before);
  EXPECT_GE(r.perc.samples, before - of_paused_rods);  // false stops pause the counting
}

TEST(PercolationRunArrest, MassModelsOfTheClumpTool) {
  // R = 7, A = 3.01, n = 5: sum of spheres M = 5 m_S is 10.7% above the cylinder and its
  // I_perp 18% below (MercuryDPM's clump tool counts the overlaps twice).
  const Material m;
  const RodGeometry cyl = RodGeometry::from_A(7, 3.01, 5, m);
  const RodGeometry sph = RodGeometry::from_A(7, 3.01, 5, m, 1.0 / 50, MassModel{true, true});
  const RodGeometry mass_only =
      RodGeometry::from_A(7, 3.01, 5, m, 1.0 / 50, MassModel{true, false});
  const double m_S = m.rho_g_cm3 * M_PI * std::pow(m.d_L_cm / 7, 3) / 6;
  EXPECT_NEAR(sph.M_g, 5 * m_S, 1e-15);
  EXPECT_NEAR(sph.M_g / cyl.M_g, 1.107, 0.001);
  EXPECT_NEAR(sph.I_perp_g_cm2 / cyl.I_perp_g_cm2, 0.819, 0.001);
  EXPECT_DOUBLE_EQ(mass_only.I_perp_g_cm2, cyl.I_perp_g_cm2);  // the two choices are independent
  EXPECT_DOUBLE_EQ(mass_only.M_g, sph.M_g);
}
