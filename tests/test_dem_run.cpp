// run_task as a whole: determinism, rod independence, observables.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>

#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;

namespace {
using rodperc::testing::same_rod;
using rodperc::testing::small_bed;

TaskInput task(int rods, double t_end, double Lstar = 0.71) {
  return rodperc::testing::task_r7(rods, t_end, Lstar, 3);
}
}  // namespace

// Tasks in blocks (docs/store_layout.md): blocks of rods run apart and concatenated give, through
// combine_rods, the whole run's per-task sums bit for bit (the rods' partials added in rod order
// in both), although summing the blocks' own totals would not in general.
TEST(PercolationRun, BlocksCombineToTheWholeTaskBitForBit) {
  TaskInput in = task(60, 6);
  in.run.trace_rods = 5;
  const TaskResult whole = run_task(small_bed(), in);
  ASSERT_GT(whole.perc.samples, 0) << "no percolating sample: the test would prove nothing";
  ASSERT_GT(whole.contact_points.size(), 0u);
  TaskResult cat;
  for (auto [b, e] : {std::pair{0, 3}, std::pair{3, 17}, std::pair{17, 41}, std::pair{41, 60}}) {
    const TaskResult blk = run_task(small_bed(), in, b, e);
    cat.rods.insert(cat.rods.end(), blk.rods.begin(), blk.rods.end());
    cat.traj_z_d_L.insert(cat.traj_z_d_L.end(), blk.traj_z_d_L.begin(), blk.traj_z_d_L.end());
    cat.trace_x_d_L.insert(cat.trace_x_d_L.end(), blk.trace_x_d_L.begin(), blk.trace_x_d_L.end());
    cat.contact_points.insert(cat.contact_points.end(), blk.contact_points.begin(),
                              blk.contact_points.end());
  }
  combine_rods(cat, whole.geometry.dt_T);
  ASSERT_EQ(cat.rods.size(), whole.rods.size());
  for (std::size_t i = 0; i < cat.rods.size(); ++i)
    EXPECT_TRUE(same_rod(cat.rods[i], whole.rods[i]));
  EXPECT_EQ(std::memcmp(&cat.perc, &whole.perc, sizeof(PercolatingStats)), 0);
  EXPECT_EQ(cat.steps, whole.steps);
  EXPECT_EQ(cat.rod_steps, whole.rod_steps);
  EXPECT_EQ(std::memcmp(&cat.t_reached_T, &whole.t_reached_T, sizeof(double)), 0);
  EXPECT_EQ(cat.traj_z_d_L, whole.traj_z_d_L);
  EXPECT_EQ(cat.trace_x_d_L, whole.trace_x_d_L);
  EXPECT_EQ(cat.contact_points, whole.contact_points);
  std::int64_t points = 0;
  for (const RodResult& r : whole.rods) points += r.contact_count;
  EXPECT_EQ(3 * points, static_cast<std::int64_t>(whole.contact_points.size()));
}

TEST(PercolationRun, BitIdenticalAcrossTwoRuns) {
  const TaskResult a = run_task(small_bed(), task(40, 6));
  const TaskResult b = run_task(small_bed(), task(40, 6));
  ASSERT_EQ(a.rods.size(), b.rods.size());
  for (std::size_t i = 0; i < a.rods.size(); ++i) EXPECT_TRUE(same_rod(a.rods[i], b.rods[i])) << i;
  EXPECT_EQ(a.traj_z_d_L, b.traj_z_d_L);
  EXPECT_EQ(a.traj_vz_V, b.traj_vz_V);
  EXPECT_EQ(a.contact_points, b.contact_points);
  EXPECT_EQ(std::memcmp(&a.perc, &b.perc, sizeof(PercolatingStats)), 0);
  EXPECT_EQ(a.rod_steps, b.rod_steps);
}

TEST(PercolationRun, RodsZeroTo99IdenticalIn100And200RodRuns) {
  const TaskResult a = run_task(small_bed(), task(100, 3));
  const TaskResult b = run_task(small_bed(), task(200, 3));
  ASSERT_EQ(a.n_samples, b.n_samples);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(same_rod(a.rods[i], b.rods[i])) << i;
  const std::size_t n = 100 * static_cast<std::size_t>(a.n_samples);
  EXPECT_TRUE(std::equal(a.traj_z_d_L.begin(), a.traj_z_d_L.end(), b.traj_z_d_L.begin()));
  EXPECT_EQ(a.traj_z_d_L.size(), n);
  // A block [100, 200) run alone equals the tail of the 200-rod run.
  const TaskResult c = run_task(small_bed(), task(200, 3), 100, 200);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(same_rod(c.rods[i], b.rods[100 + i])) << i;
}

TEST(PercolationRun, RodsEnterTheBedAndObservablesAreConsistent) {
  const TaskResult r = run_task(small_bed(), task(30, 45, 1.0));
  ASSERT_EQ(r.status, "done") << r.failure_reason;
  const double fall_T = std::sqrt(2.0 * (1.0 + 0.5 * r.geometry.l_d_L));  // free fall to z = 0
  int entered = 0;
  for (const RodResult& rr : r.rods) {
    if (rr.entry_time_T >= 0) {
      ++entered;
      // Free fall until the first touch of a bed sphere's top: never earlier than free fall.
      EXPECT_GE(rr.entry_time_T, fall_T - 1e-3);
    }
    if (rr.trapped) {
      EXPECT_GE(rr.trap_time_T, rr.entry_time_T);
      EXPECT_GE(rr.Z_trap, 2);
      EXPECT_LE(rr.distinct_trap, rr.Z_trap);
      EXPECT_GE(rr.theta_trap_deg, 0);
      EXPECT_LE(rr.theta_trap_deg, 90);
      for (int k = 0; k < std::min(rr.Z_trap, kTrapContactSlots); ++k) {
        EXPECT_GE(rr.contact_polar_trap_deg[k], 0);
        EXPECT_LE(rr.contact_polar_trap_deg[k], 180);
      }
      EXPECT_NEAR(rr.trap_depth_d_L, -rr.final_z_d_L, 0.5);  // stopping distance is short
    }
  }
  EXPECT_EQ(entered, 30);
  // L* = 1 rods at R = 7 trap within a few d_L (paper: ~all above 15 d_L).
  // Frictionless rods rock in their cage for tens of T before the window criterion holds.
  EXPECT_GT(r.trapped_count(), 12);
  // Z of trapped rods: 5 (paper): 3 translations + 2 rotations blocked by frictionless contacts.
  int five = 0;
  for (const RodResult& rr : r.rods) five += rr.trapped && rr.Z_trap == 5;
  EXPECT_GE(five, r.trapped_count() * 2 / 3);
  EXPECT_EQ(r.traj_z_d_L.size(), r.rods.size() * static_cast<std::size_t>(r.n_samples));
}

TEST(PercolationRun, ShortRodsPercolateAndFillTheStatistics) {
  const TaskResult r = run_task(small_bed(), task(40, 10, 0.43));
  ASSERT_EQ(r.status, "done");
  EXPECT_GT(r.perc.samples, 1000);
  std::int64_t hist = 0, contacts = 0;
  for (auto h : r.perc.theta_hist) hist += h;
  for (auto h : r.perc.contact_angle_hist) contacts += h;
  EXPECT_EQ(hist, r.perc.samples);
  EXPECT_EQ(static_cast<double>(contacts), r.perc.Z_sum);
  const double meanZ = r.perc.Z_sum / static_cast<double>(r.perc.samples);
  EXPECT_GT(meanZ, 0.005);  // mostly free flight
  EXPECT_LT(meanZ, 0.5);
  const double meanZ_contact = r.perc.Z_sum / static_cast<double>(r.perc.samples_in_contact);
  EXPECT_GE(meanZ_contact, 1.0);  // the paper's <Z>: 1 to 2
  EXPECT_LT(meanZ_contact, 2.5);
  const double k = r.Krot_over_Ktra();
  EXPECT_GT(k, 0.0);
  EXPECT_LT(k, 3.0);
  EXPECT_LE(r.contact_points.size(), 3u * 8u * 40u);
  for (std::size_t i = 0; i + 2 < r.contact_points.size(); i += 3) {
    const double n2 = r.contact_points[i] * r.contact_points[i] +
                      r.contact_points[i + 1] * r.contact_points[i + 1] +
                      r.contact_points[i + 2] * r.contact_points[i + 2];
    EXPECT_NEAR(n2, 1.0, 1e-5);
  }
}

TEST(PercolationRun, AbsurdTimeStepFailsWithAReason) {
  TaskInput in = task(3, 5, 0.43);
  in.run.dt_fraction = 30.0;  // dt = 30 t_c: contacts explode
  const TaskResult r = run_task(small_bed(), in);
  EXPECT_EQ(r.status, "failed");
  EXPECT_TRUE(r.failure_reason.find("runaway") != std::string::npos) << r.failure_reason;
  EXPECT_NE(r.failure_reason.find("rod 0"), std::string::npos) << r.failure_reason;
  in.run.dt_fraction = 1.0;  // dt = t_c: unstable, the energy of bounced rods grows
  EXPECT_EQ(run_task(small_bed(), in).status, "failed");
}

TEST(PercolationRun, InvalidInputsAreRefusedBeforeWork) {
  TaskInput in = task(0, 5);
  EXPECT_THROW(run_task(small_bed(), in), InputError);
  in = task(10, -1);
  EXPECT_THROW(run_task(small_bed(), in), InputError);
  in = task(10, 5);
  in.A = 6;  // > n = 5
  in.n = 5;
  EXPECT_THROW(run_task(small_bed(), in), InputError);
  in = task(10, 5);
  EXPECT_THROW(run_task(small_bed(), in, 5, 20), InputError);
}

TEST(PercolationRun, ARodStartedInsideAContactIsNotARunaway) {
  // A sphere pressed 0.002 d_L into a bed sphere, at rest: the spring pushes it out with far
  // more kinetic energy than 0.1 M g d_L. The energy check counts the elastic energy it
  // started with, so this is a normal task.
  const Bed& bed = small_bed();
  TaskInput in = task(1, 2);
  in.A = 1;
  in.n = 1;
  const double reach = 0.5 * (1.0 + 1.0 / 7.0);
  const TaskResult r = run_task(bed, in, 0, -1, {}, [&](std::int64_t) {
    RodState s;
    s.r[0] = bed.x[0];
    s.r[1] = bed.y[0];
    s.r[2] = bed.z[0] + reach - 0.002;
    return s;
  });
  EXPECT_EQ(r.status, "done") << r.failure_reason;
}

// Full trajectories (RunParams::trace_rods): the first trace_rods rods store x, y and the axis
// per sample; the stored z and theta are the same state, tracing changes no other result, and
// a block of rods traces the same rods as the whole task.
TEST(PercolationRun, TracedRodsStoreTheirWholeStateConsistentWithZAndTheta) {
  TaskInput in = task(10, 30);  // L* = 1 at R = 5: rods trap and are frozen
  in.size_ratio = 5;
  in.A = 5;
  in.n = 5;
  in.run.confirm_window_T = 1;  // freeze soon after the stop
  const TaskResult plain = run_task(small_bed(), in);
  in.run.trace_rods = 8;
  const TaskResult r = run_task(small_bed(), in);
  ASSERT_EQ(r.status, "done");
  EXPECT_EQ(plain.n_trace, 0);
  EXPECT_TRUE(plain.trace_x_d_L.empty());
  ASSERT_EQ(r.n_trace, 8);
  const std::size_t ns = static_cast<std::size_t>(r.n_samples);
  for (const auto* v : {&r.trace_x_d_L, &r.trace_y_d_L, &r.trace_ux, &r.trace_uy, &r.trace_uz})
    ASSERT_EQ(v->size(), 8 * ns);
  // Tracing is observation only.
  for (std::size_t i = 0; i < r.rods.size(); ++i)
    EXPECT_TRUE(same_rod(r.rods[i], plain.rods[i])) << i;
  EXPECT_EQ(r.traj_z_d_L, plain.traj_z_d_L);
  EXPECT_EQ(r.traj_theta_deg, plain.traj_theta_deg);
  EXPECT_EQ(std::memcmp(&r.perc, &plain.perc, sizeof(PercolatingStats)), 0);
  int frozen = 0, moved = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    frozen += r.rods[i].frozen;
    // t = 0: the initial state, exactly.
    const RodState s0 = initial_rod_state(small_bed().box, r.geometry, in.seed,
                                          static_cast<std::int64_t>(i), in.run.drop_gap_d_L);
    EXPECT_EQ(r.trace_x_d_L[i * ns], static_cast<float>(s0.r[0]));
    EXPECT_EQ(r.trace_y_d_L[i * ns], static_cast<float>(s0.r[1]));
    EXPECT_EQ(r.trace_uz[i * ns], static_cast<float>(s0.u[2]));
    double drift = 0;
    for (std::size_t j = 0; j < ns; ++j) {
      const std::size_t k = i * ns + j;
      const double ux = r.trace_ux[k], uy = r.trace_uy[k], uz = r.trace_uz[k];
      EXPECT_NEAR(ux * ux + uy * uy + uz * uz, 1.0, 1e-6) << i << " " << j;
      // theta = acos|u_z| (both rounded to f32 from the same double state).
      EXPECT_NEAR(std::cos(r.traj_theta_deg[k] * M_PI / 180), std::fabs(uz), 2e-6) << i << " " << j;
      EXPECT_TRUE(std::isfinite(r.trace_x_d_L[k]) && std::isfinite(r.trace_y_d_L[k]));
      drift = std::fmax(drift, std::hypot(r.trace_x_d_L[k] - r.trace_x_d_L[i * ns],
                                          r.trace_y_d_L[k] - r.trace_y_d_L[i * ns]));
    }
    moved += drift > 1e-3;
    if (r.rods[i].frozen) {
      // Frozen: the remaining samples repeat the state.
      EXPECT_EQ(r.trace_x_d_L[i * ns + ns - 1], r.trace_x_d_L[i * ns + ns - 2]);
      EXPECT_EQ(r.trace_uz[i * ns + ns - 1], r.trace_uz[i * ns + ns - 2]);
    }
  }
  EXPECT_GT(frozen, 0) << "the test needs a frozen traced rod; trapped: " << r.trapped_count();
  EXPECT_GT(moved, 0) << "rods in contact with the bed drift sideways: x, y must change";
  // A block [5, 10) of the same task traces rods 5..7, the same values.
  const TaskResult b = run_task(small_bed(), in, 5, 10);
  ASSERT_EQ(b.n_trace, 3);
  for (std::size_t k = 0; k < 3 * ns; ++k) {
    EXPECT_EQ(b.trace_x_d_L[k], r.trace_x_d_L[5 * ns + k]);
    EXPECT_EQ(b.trace_uy[k], r.trace_uy[5 * ns + k]);
  }
  EXPECT_EQ(run_task(small_bed(), in, 8, 10).n_trace, 0);
  in.run.trace_rods = -1;
  EXPECT_THROW(run_task(small_bed(), in), InputError);
}
