// The index on arrested rods (docs/index.md): v_p with caged rods and rocking tails, the
// stopping distance from the aligned speed, and the passing/trapping rule.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/percolation_run.hpp"
#include "index/campaign_index.hpp"
#include "index/percolation_velocity.hpp"
#include "index/stopping.hpp"
#include "index/stopping_speed.hpp"
#include "index/trapping.hpp"

using namespace rodperc;
using namespace rodperc::index;

namespace {

struct Stops {
  double v = 0.2, v_spread = 0.01;
  double lambda = 6;  // arrest depths ~ D0 + Exp(lambda)
  double D0 = 0;
  double stop_share = 1;     // share of the rods that stop at all (others fall for ever)
  double caged_share = 0.5;  // of the stopped rods: caged (never detected); the rest trapped
  double detection_lag_T = 15;
  double t_d = 0, k = 1;   // deceleration before the stop (stopping_model); 0: none
  double rock_d_L = 6e-3;  // rocking amplitude after the stop
};

// Rods enter at t ~ 0.3 T, fall at their own speed, and stop (if they do) at their depth,
// rocking in place afterwards.
TaskResult stopping_rods(int rods, double t_end, const Stops& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  TaskResult r;
  r.input.size_ratio = 7;
  r.input.A = 7;
  r.input.n = 11;
  r.input.run.n_rods = rods;
  r.input.run.t_end_T = t_end;
  r.input.run.sample_dt_T = 0.1;
  r.geometry = task_geometry(r.input);
  const TaskSampling s = task_sampling(r.input.run, r.geometry);
  r.n_samples = s.n_samples;
  r.rods.resize(rods);
  r.traj_z_d_L.assign(static_cast<std::size_t>(rods) * s.n_samples, 0.f);
  std::normal_distribution<double> nv(p.v, p.v_spread);
  std::exponential_distribution<double> ex(1 / p.lambda);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < rods; ++i) {
    RodResult& rr = r.rods[i];
    const double te = 0.2 + 0.2 * u(rng), v = nv(rng);
    const bool stops = u(rng) < p.stop_share;
    const double D = stops ? p.D0 + ex(rng) : INFINITY;
    const double s_d = p.t_d > 0 ? v * p.t_d / (p.k + 1) : 0;
    const double t_a = te + (D - s_d) / v + p.t_d;  // arrival at D
    const bool arrested = stops && t_a + 1 < t_end;
    const bool caged = arrested && u(rng) < p.caged_share;
    rr.entry_time_T = te;
    for (int j = 0; j < s.n_samples; ++j) {
      const double t = j * s.interval_T;
      double z;
      if (t < te)
        z = 0.2;
      else if (!arrested || t < t_a - p.t_d)
        z = -v * (t - te);
      else if (t < t_a)
        z = -D + stopping_model(t - t_a, v, p.t_d, p.k);
      else
        z = -D + p.rock_d_L * std::sin(2 * M_PI * 4 * (t - t_a));
      r.traj_z_d_L[static_cast<std::size_t>(i) * s.n_samples + j] = static_cast<float>(z);
    }
    if (arrested) {
      rr.arrested = 1;
      rr.arrest_time_T = t_a;
      rr.arrest_depth_d_L = D;
      rr.caged = caged ? 1 : 0;
      if (!caged && t_a + p.detection_lag_T < t_end) {
        rr.trapped = 1;
        rr.trap_time_T = t_a + p.detection_lag_T;
        rr.trap_depth_d_L = D;
      } else {
        rr.caged = 1;
      }
    }
    rr.final_z_d_L = r.traj_z_d_L[static_cast<std::size_t>(i) * s.n_samples + s.n_samples - 1];
  }
  r.t_reached_T = t_end;
  return r;
}

// The index as it was before arrests: rods counted until the detector fired, bins of 3 rods.
TaskResult as_detected(TaskResult r) {
  for (RodResult& rr : r.rods) {
    rr.arrested = rr.trapped;
    rr.arrest_time_T = rr.trap_time_T;
  }
  return r;
}
// Two tasks of 150 rods that approach at v = 0.2 V and decelerate over t_d = 4 T with k = 1
// before they stop 6 d_L + Exp(3) deep.
std::vector<TaskResult> decelerating_tasks() {
  Stops p;
  p.t_d = 4;
  p.k = 1;
  p.D0 = 6;
  p.lambda = 3;
  p.v_spread = 0.0;
  std::vector<TaskResult> tasks;
  for (std::uint64_t seed : {1, 2}) tasks.push_back(stopping_rods(150, 120, p, seed));
  return tasks;
}
}  // namespace

TEST(IndexArrest, VpIsRecoveredWithCagedRodsAndRockingTails) {
  Stops p;
  p.stop_share = 0.5;
  const TaskResult r = stopping_rods(300, 100, p, 7);
  int caged = 0;
  for (const auto& rr : r.rods) caged += rr.caged;
  ASSERT_GT(caged, 30);
  const PercolationVelocity vp = percolation_velocity(r);
  ASSERT_TRUE(vp.ok) << vp.reason;
  EXPECT_NEAR(vp.vp_V, 0.2, 3 * vp.vp_err_V + 0.004);
  EXPECT_EQ(vp.min_rods_in_bin, 30);  // 10% of the 300 entered rods
  // The same store read the old way: caged rods never leave z_bar, trapped ones 15 T late,
  // and the fit runs down to bins of 3 rods. It fails the store by far.
  PercolationVelocityParams old;
  old.min_rod_fraction = 0;
  const PercolationVelocity det = percolation_velocity(as_detected(r), old);
  ASSERT_TRUE(det.ok) << det.reason;
  EXPECT_LT(det.vp_V, 0.8 * 0.2);
  EXPECT_GT(std::fabs(det.vp_V - 0.2), 5 * det.vp_err_V);
}

TEST(IndexArrest, AFlatTailOfFewRodsStaysOutOfTheFit) {
  // Every rod stops by ~30 T except that all arrest flags are missing for 5 of 300 (say a
  // detector that never fires and a rest shorter than rest_time): they sit at constant depth.
  Stops p;
  p.lambda = 3;
  TaskResult r = stopping_rods(300, 100, p, 9);
  for (int i = 0; i < 5; ++i) {
    RodResult& rr = r.rods[i];
    if (!rr.arrested) continue;
    rr.arrested = rr.trapped = rr.caged = 0;
  }
  const PercolationVelocity vp = percolation_velocity(r);
  ASSERT_TRUE(vp.ok) << vp.reason;
  EXPECT_NEAR(vp.vp_V, 0.2, 3 * vp.vp_err_V + 0.006);
  PercolationVelocityParams old;
  old.min_rod_fraction = 0;
  const PercolationVelocity tail = percolation_velocity(r, old);
  ASSERT_TRUE(tail.ok) << tail.reason;
  EXPECT_GT(tail.tau_last_T, vp.tau_last_T + 20);  // the tail of 5 rods carried the lever arm
  EXPECT_LT(tail.vp_V, 0.9 * vp.vp_V);
}

TEST(IndexArrest, StoppingDistanceFromTheAlignedSpeed) {
  // Approach at v = 0.2 V, deceleration over t_d = 4 T with k = 1 (speed falls linearly in
  // time): the departure from the linear approach is at s = v t_d / 2 = 0.4 d_L, and the speed
  // is below 85% of v from h = 0.4 x 0.85^2 = 0.289 d_L down.
  std::vector<TaskResult> tasks = decelerating_tasks();
  const std::vector<const TaskResult*> ptr = {&tasks[0], &tasks[1]};
  StoppingSpeedCurve curve;
  const StoppingSpeedFit f = stopping_distance_speed(ptr, {}, &curve);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.v_approach_V, 0.2, 0.005);
  EXPECT_NEAR(f.s_d_d_L, 0.4 * 0.85 * 0.85, std::fmax(3 * f.s_d_err_d_L, 0.03));
  EXPECT_GT(f.rods, 250);
  // Another fraction, another height: s_d = s (fraction)^2 for k = 1.
  StoppingSpeedParams half;
  half.speed_fraction = 0.5;
  EXPECT_NEAR(stopping_distance_speed(ptr, half).s_d_d_L, 0.4 * 0.25, 0.03);
  // The model fit, the second estimate, finds the departure itself.
  const StoppingFit m = stopping_distance(ptr);
  ASSERT_TRUE(m.ok) << m.reason;
  EXPECT_NEAR(m.s_d_d_L, 0.4, std::fmax(3 * m.s_d_err_d_L, 0.05));
  // Rods that never stop give nothing to align.
  Stops none;
  none.stop_share = 0;
  const TaskResult n = stopping_rods(50, 40, none, 3);
  const StoppingSpeedFit g = stopping_distance_speed({&n});
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.reason.find("too few arrested rods"), std::string::npos) << g.reason;
}

TEST(IndexArrest, AStoppingDistanceThatASpeedDipAboveCannotFool) {
  // The same deceleration (s_d = 0.289 d_L at 85%), and every rod pauses for 1 T at 30% of its
  // speed 7 to 8 T before its arrest, 1.0-1.1 d_L above it: the mean speed dips below the
  // threshold there. Read from the approach range down (the earlier definition) s_d lands on the
  // dip; read from the arrest up, on the deceleration.
  std::vector<TaskResult> tasks = decelerating_tasks();
  for (TaskResult& r : tasks) {
    const int ns = r.n_samples;
    for (std::size_t i = 0; i < r.rods.size(); ++i) {
      if (!r.rods[i].arrested) continue;
      float* z = &r.traj_z_d_L[i * static_cast<std::size_t>(ns)];
      const double t_a = r.rods[i].arrest_time_T, te = r.rods[i].entry_time_T;
      // Before the pause the rod is lower by the distance the pause does not descend (the
      // arrest point stays where it is).
      const double lift = 0.7 * 0.2 * 1.0;
      for (int j = 0; j < ns; ++j) {
        const double t = j * 0.1, dt = t - t_a;
        if (t < te + 0.5 || dt > -7) continue;
        z[j] -= static_cast<float>(dt <= -8 ? lift : lift * (-7 - dt));
      }
    }
  }
  const std::vector<const TaskResult*> ptr = {&tasks[0], &tasks[1]};
  StoppingSpeedCurve c;
  const StoppingSpeedFit f = stopping_distance_speed(ptr, {}, &c);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.s_d_d_L, 0.4 * 0.85 * 0.85, std::fmax(3 * f.s_d_err_d_L, 0.03));
  EXPECT_LT(f.s_d_err_d_L, 0.05);
  ASSERT_TRUE(std::isfinite(f.s_d_first_d_L));
  EXPECT_GT(f.s_d_first_d_L, 0.9) << "the dip should fool the first crossing";
}

TEST(IndexArrest, ArrestSampleIgnoresRockingBelowEps) {
  const float z[] = {0.0f, -1.0f, -2.0f, -2.5f, -2.51f, -2.49f, -2.505f, -2.5f};
  EXPECT_EQ(arrest_sample(z, 8, 0.02), 3);
  EXPECT_EQ(arrest_sample(z, 8, 0.006), 6);  // -2.49 is the last sample 0.01 away
  EXPECT_EQ(arrest_sample(z, 1, 0.02), 0);
}

TEST(IndexRegime, ChiSquaredQuantilesOfEvenDegrees) {
  EXPECT_NEAR(chi2_quantile_even(1, 0.975), 7.3778, 1e-4);
  EXPECT_NEAR(chi2_quantile_even(1, 0.025), 0.050636, 1e-5);
  EXPECT_NEAR(chi2_quantile_even(2, 0.975), 11.1433, 1e-4);
  EXPECT_NEAR(chi2_quantile_even(5, 0.5), 9.3418, 1e-4);
  EXPECT_NEAR(chi2_quantile_even(20, 0.025), 24.4330, 1e-3);
  // Large k (a thousand arrested rods): no under- or overflow, and the Wilson-Hilferty branch
  // (k > 2000) meets the exact one. chi2_{0.975}(2000) = 2125.842, chi2_{0.025}(2000) = 1877.946
  // (scipy).
  EXPECT_NEAR(chi2_quantile_even(1000, 0.975), 2125.84, 0.05);
  EXPECT_NEAR(chi2_quantile_even(1000, 0.025), 1877.946, 0.05);
  EXPECT_NEAR(chi2_quantile_even(2001, 0.975) / chi2_quantile_even(2000, 0.975), 4002.0 / 4000.0,
              1e-3);
  const double q = chi2_quantile_even(5000, 0.5);
  EXPECT_NEAR(q, 9999.333, 0.5);
}

TEST(IndexRegime, OneRodInThreeHundredDoesNotMakeACaseTrapping) {
  // 300 rods that percolated about 25 d_L.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(20, 30);
  std::vector<double> free;
  for (int i = 0; i < 300; ++i) free.push_back(u(rng));
  RegimeCall c = classify_regime({}, free);
  EXPECT_EQ(c.regime, Regime::Passing);
  EXPECT_TRUE(std::isinf(c.lambda_hi_d_L));
  EXPECT_NEAR(c.depth_percolated_d_L, 25, 1);
  // One rod trapped at 19 d_L after 80 T: still passing.
  std::vector<double> f299(free.begin(), free.end() - 1);
  c = classify_regime({19.0}, f299);
  EXPECT_EQ(c.regime, Regime::Passing);
  EXPECT_GT(c.lambda_lo_d_L, 10 * c.depth_percolated_d_L);
  // The old rule ("any rod trapped") would have called it trapping; many trapped is trapping.
  std::exponential_distribution<double> ex(1.0 / 3.0);
  std::vector<double> arrested, rest;
  for (int i = 0; i < 300; ++i) {
    const double d = ex(rng);
    if (d < 25)
      arrested.push_back(d);
    else
      rest.push_back(25);
  }
  c = classify_regime(arrested, rest);
  EXPECT_EQ(c.regime, Regime::Trapping);
  EXPECT_LT(c.lambda_lo_d_L, 3.0);
  EXPECT_GT(c.lambda_hi_d_L, 3.0);
  // Twenty of 300 stopped: lambda of a few hundred d_L, not resolved by a 25 d_L run.
  std::vector<double> a20(20, 12.0), f280(free.begin(), free.begin() + 280);
  EXPECT_EQ(classify_regime(a20, f280).regime, Regime::Undecided);
  EXPECT_EQ(classify_regime({}, {}).reason, "no rods");
}

TEST(IndexRegime, TheIndexShowsTheThreeClasses) {
  Stops pass;
  pass.stop_share = 1.0 / 300;  // about one rod of 300 stops
  pass.v = 0.25;
  pass.lambda = 15;
  Stops trap;
  trap.lambda = 3;
  std::vector<TaskResult> res = {stopping_rods(300, 100, pass, 11),
                                 stopping_rods(300, 100, trap, 12)};
  res[1].input.A = res[1].geometry.A = 7.0;
  res[0].input.A = 3.01;
  res[0].input.n = 5;
  res[0].geometry = task_geometry(res[0].input);
  std::vector<IndexTask> rows(2);
  for (int i = 0; i < 2; ++i) {
    rows[i].row = i;
    rows[i].id = "t" + std::to_string(i);
    rows[i].R = 7;
    rows[i].Lstar = res[i].geometry.Lstar;
    rows[i].n = res[i].geometry.n;
  }
  const StoreIndex idx = build_index(rows, [&](const IndexTask& t) { return res[t.row]; });
  const Table* g = idx.find("groups");
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(g->rows, 2u);
  EXPECT_EQ(g->find("regime")->s[0], "passing");
  EXPECT_EQ(g->find("passing")->i[0], 1);
  EXPECT_EQ(g->find("regime")->s[1], "trapping");
  EXPECT_EQ(g->find("passing")->i[1], 0);
  EXPECT_NEAR(g->find("lambda_d_L")->f[1], 3.0, 0.8);
}
