// The percolation velocity of one task (src/index/percolation_velocity): a known fall speed is
// recovered, arrested rods leave the average at their arrest, refusals say why, a real task fits.
// Moved here from test_store_layout.cpp: it tests index/, not the store.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "bed/bed_protocol.hpp"
#include "dem/percolation_run.hpp"
#include "index/percolation_velocity.hpp"
#include "task_input.hpp"

using namespace rodperc;

namespace {

TaskInput input(double R, double A, int n, std::uint64_t seed, int rods, double t_end) {
  return rodperc::testing::task_input(R, A, n, seed, rods, t_end);
}

// The rod task of test_store_layout.cpp: R = 7, L* = 0.43 in a 300-sphere bed, 8 rods.
const TaskResult& real_rod_task() {
  static const TaskResult r = [] {
    const Bed bed = make_bed_for_seed(1, 300, Material{});
    TaskInput rod = input(7, 3.01, 5, 1, 8, 15);
    rod.run.trace_rods = 5;
    return run_task(bed, rod);
  }();
  return r;
}

// Rods falling at constant speed v from their entry times, with no trapping.
TaskResult synthetic(double v, int rods, double t_end, double noise = 0) {
  TaskResult r;
  r.input = input(7, 3.01, 5, 1, rods, t_end);
  r.input.run.sample_dt_T = 0.05;
  r.geometry = task_geometry(r.input);
  const TaskSampling s = task_sampling(r.input.run, r.geometry);
  r.n_samples = s.n_samples;
  r.rods.resize(rods);
  r.traj_z_d_L.assign(static_cast<std::size_t>(rods) * s.n_samples, 0.f);
  r.traj_theta_deg = r.traj_vz_V = r.traj_z_d_L;
  for (int i = 0; i < rods; ++i) {
    const double te = 0.3 + 0.01 * i;
    r.rods[i].entry_time_T = te;
    for (int j = 0; j < s.n_samples; ++j) {
      const double t = j * s.interval_T;
      const double z = t < te ? 0.2 : -v * (t - te) + noise * std::sin(7.0 * j + i);
      r.traj_z_d_L[static_cast<std::size_t>(i) * s.n_samples + j] = static_cast<float>(z);
    }
  }
  r.t_reached_T = t_end;
  return r;
}
}  // namespace

TEST(PercolationVelocity, RecoversAConstantFallSpeed) {
  const PercolationVelocity f = percolation_velocity(synthetic(0.25, 10, 20));
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.vp_V, 0.25, 1e-4);
  EXPECT_LT(f.vp_err_V, 1e-4);
  EXPECT_EQ(f.rods, 10);
  EXPECT_GE(f.tau_first_T, 2.0);  // entry transient skipped
  const PercolationVelocity g = percolation_velocity(synthetic(0.25, 10, 20, 0.3));
  ASSERT_TRUE(g.ok);
  EXPECT_NEAR(g.vp_V, 0.25, 0.01);
  EXPECT_GT(g.vp_err_V, 0);
}

TEST(PercolationVelocity, ArrestedRodsLeaveTheAverageAtTheirArrest) {
  TaskResult r = synthetic(0.25, 10, 20);
  // Half the rods stop at t = 6 and stay: without the cut the slope would flatten.
  const TaskSampling s = task_sampling(r.input.run, r.geometry);
  for (int i = 0; i < 5; ++i) {
    r.rods[i].trapped = 1;
    r.rods[i].arrested = 1;
    r.rods[i].arrest_time_T = 6.0;
    r.rods[i].trap_time_T = 16.0;  // the detector fires 10 T later: the arrest is what counts
    for (int j = 0; j < s.n_samples; ++j)
      if (j * s.interval_T >= 6.0)
        r.traj_z_d_L[static_cast<std::size_t>(i) * s.n_samples + j] = -1.4f;
  }
  const PercolationVelocity f = percolation_velocity(r);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.vp_V, 0.25, 1e-4);
}

TEST(PercolationVelocity, SaysWhyItCannotFit) {
  TaskResult none = synthetic(0.25, 4, 20);
  for (auto& rr : none.rods) rr.entry_time_T = -1;
  PercolationVelocity f = percolation_velocity(none);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("no percolating rods"), std::string::npos) << f.reason;
  f = percolation_velocity(synthetic(0.25, 10, 4.45));  // ends soon after the rods pass z = -1
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("too few points"), std::string::npos) << f.reason;
  f = percolation_velocity(TaskResult{});
  EXPECT_FALSE(f.ok);
  // A real task: rods percolate at R = 7, L* = 0.43.
  const PercolationVelocity real = percolation_velocity(real_rod_task());
  EXPECT_TRUE(real.ok) << real.reason;
  EXPECT_GT(real.vp_V, 0);
}
