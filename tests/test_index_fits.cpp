// The index (src/index): fits on synthetic data whose answers are known, within the errors they
// state; refusals that say why. The /index group of a store and `rodperc index`:
// test_index_cli.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "index/campaign_index.hpp"
#include "index/percolation_velocity.hpp"
#include "index/stopping.hpp"
#include "index/trapping.hpp"
#include "index_fixtures.hpp"

using namespace rodperc;
using namespace rodperc::index;
using rodperc::testing::campaign;
using rodperc::testing::Synth;
using rodperc::testing::synthetic_task;

namespace {

// Trap depths from an exponential of mean lambda; each rod reaches, by the end of the run, an
// independent depth C in [censor, censor + 5]: it is trapped when its trap depth is above C, and
// free at C otherwise (non-informative censoring, as a run of fixed length does).
void draw_depths(std::mt19937_64& rng, double lambda, int N, double censor,
                 std::vector<double>& trap, std::vector<double>& free) {
  std::exponential_distribution<double> ex(1.0 / lambda);
  std::uniform_real_distribution<double> u(0, 1);
  trap.clear();
  free.clear();
  for (int i = 0; i < N; ++i) {
    const double d = ex(rng), C = censor + 5 * u(rng);
    if (d <= C)
      trap.push_back(d);
    else
      free.push_back(C);
  }
}

}  // namespace

// ---- penetration length ----

TEST(IndexTrapLength, RecoversLambdaWithinItsStatedError) {
  std::mt19937_64 rng(12345);
  int within2 = 0, within3 = 0, total = 0;
  for (double lambda : {1.5, 4.0, 8.0}) {
    for (int rep = 0; rep < 30; ++rep) {
      std::vector<double> trap, free;
      draw_depths(rng, lambda, 600, 15.0, trap, free);
      const TrapLengthFit f = fit_trap_length(trap, free);
      ASSERT_TRUE(f.ok) << f.reason;
      ASSERT_GT(f.lambda_err_d_L, 0);
      const double pull = (f.lambda_d_L - lambda) / f.lambda_err_d_L;
      within2 += std::fabs(pull) < 2;
      within3 += std::fabs(pull) < 3;
      ++total;
      // The least-squares fit and the maximum-likelihood check agree within the error.
      EXPECT_LT(std::fabs(f.lambda_d_L - f.lambda_ml_d_L), 2 * f.lambda_err_d_L);
      // The fitted range ends at a trap depth, inside the drawn range.
      EXPECT_LE(f.depth_max_d_L, 20.0);
      EXPECT_GT(f.depth_max_d_L, 3 * lambda > 15 ? 5.0 : 2 * lambda);
      // The error is of the size counting statistics allow (lambda / sqrt(N_trap)).
      EXPECT_LT(f.lambda_err_d_L,
                2.0 * lambda / std::sqrt(static_cast<double>(f.trapped_in_range)));
    }
  }
  // Gaussian: 95.4% within 2 sigma, 99.7% within 3.
  EXPECT_GE(within3, total - 1) << within3 << " of " << total;
  EXPECT_GE(within2, static_cast<int>(0.85 * total)) << within2 << " of " << total;
}

TEST(IndexTrapLength, SaysWhyItCannotFit) {
  TrapLengthFit f = fit_trap_length({1.0, 2.0, 0.5}, std::vector<double>(100, 20.0));
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.lambda_d_L));
  EXPECT_NE(f.reason.find("too few trapped rods"), std::string::npos) << f.reason;
  f = fit_trap_length({}, std::vector<double>(10, 20.0));
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("no rod trapped"), std::string::npos) << f.reason;
  f = fit_trap_length({}, {});
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("no rods"), std::string::npos) << f.reason;
  // Too few rods still at risk below the surface: no range to fit.
  f = fit_trap_length(std::vector<double>(6, 0.0), std::vector<double>(3, -0.2));
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.lambda_d_L));
}

TEST(IndexTrapLength, RodsStuckNearTheSurfaceAreCensoredNotCounted) {
  // Rods rocking in a cage near the top never meet the trap criterion: free at the end, at
  // shallow depths. Each is censored at its own depth, so the deep part of the curve stays.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.3, 2.0);
  int in3 = 0;
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<double> trap, free;
    draw_depths(rng, 3.0, 500, 25.0, trap, free);
    for (int i = 0; i < 30; ++i) free.push_back(u(rng));
    const TrapLengthFit f = fit_trap_length(trap, free);
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_GT(f.depth_max_d_L, 8.0);
    EXPECT_EQ(f.censored, 30);
    in3 += std::fabs(f.lambda_d_L - 3.0) < 3 * f.lambda_err_d_L;
  }
  EXPECT_GE(in3, 19);
}

TEST(IndexTrapLength, KaplanMeierIsTheTrappedFractionWithoutCensoring) {
  const std::vector<double> trap = {0.5, 1.0, 1.0, 2.0, 4.0};
  const std::vector<double> grid = {0.0, 0.7, 1.0, 3.0, 10.0};
  // Three rods never trap but went deeper than every trap: no censoring inside the range.
  const std::vector<double> F = trapped_fraction_km(trap, {20, 20, 20}, grid);
  const std::vector<double> want = {0, 1.0 / 8, 3.0 / 8, 4.0 / 8, 5.0 / 8};
  for (std::size_t i = 0; i < grid.size(); ++i) EXPECT_NEAR(F[i], want[i], 1e-12) << grid[i];
  // A rod censored at 0.7 leaves the risk set: the later steps are larger than 1/8.
  const std::vector<double> G = trapped_fraction_km(trap, {0.7, 20, 20}, grid);
  EXPECT_NEAR(G[1], 1.0 / 8, 1e-12);
  EXPECT_NEAR(G[2], 1 - (7.0 / 8) * (4.0 / 6), 1e-12);
}

TEST(IndexTrapLength, ThePapersEstimatorRecoversLambdaWhenEveryRodTraps) {
  std::mt19937_64 rng(31);
  for (double lambda : {1.5, 4.0}) {
    double mean = 0;
    for (int rep = 0; rep < 20; ++rep) {
      std::vector<double> trap, free;
      draw_depths(rng, lambda, 500, 1e9, trap, free);  // no censoring: every rod traps
      ASSERT_TRUE(free.empty());
      const PaperTrapLengthFit f = fit_trap_length_paper(trap, 500);
      ASSERT_TRUE(f.ok) << f.reason;
      EXPECT_EQ(f.points, 500);
      EXPECT_GT(f.lambda_err_d_L, 0);
      // The unweighted fit of one cumulative curve: its points are correlated and its stated
      // error too small, so the scatter is checked against counting statistics instead.
      EXPECT_LT(std::fabs(f.lambda_d_L - lambda), 4 * lambda / std::sqrt(500.0));
      mean += f.lambda_d_L / 20;
    }
    EXPECT_NEAR(mean, lambda, 3 * lambda / std::sqrt(20 * 500.0));  // no bias
  }
}

TEST(IndexTrapLength, ThePapersEstimatorIsBiasedByRodsFreeNearTheSurface) {
  // 20% of the rods rock near the surface to the end: the paper counts them as never trapping,
  // so N_trap/N saturates at 0.8 and its fit lengthens lambda; the censored fit does not.
  std::mt19937_64 rng(77);
  double paper = 0, censored = 0;
  const int reps = 20;
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<double> trap, free;
    draw_depths(rng, 3.0, 400, 1e9, trap, free);
    std::uniform_real_distribution<double> u(0.2, 1.5);
    for (int i = 0; i < 100; ++i) free.push_back(u(rng));
    const PaperTrapLengthFit pf = fit_trap_length_paper(trap, 500);
    const TrapLengthFit cf = fit_trap_length(trap, free);
    ASSERT_TRUE(pf.ok && cf.ok) << pf.reason << cf.reason;
    paper += pf.lambda_d_L / reps;
    censored += cf.lambda_d_L / reps;
  }
  // The censored fit counts the caged rods' exposure (about 100 x 0.85 d_L over 400 traps:
  // +0.21 d_L), the paper's fit a saturated curve (much more).
  EXPECT_NEAR(censored, 3.21, 0.12) << "paper " << paper;
  EXPECT_GT(paper, censored + 0.5) << "the paper's estimator should lengthen lambda";
  // Free rods far below every trap (percolating when the run ends) lengthen it too: the curve
  // saturates at 0.8 wherever the free rods are.
  std::vector<double> trap, free;
  draw_depths(rng, 3.0, 2000, 1e9, trap, free);
  const PaperTrapLengthFit deep = fit_trap_length_paper(trap, 2500);
  ASSERT_TRUE(deep.ok);
  EXPECT_GT(deep.lambda_d_L, 3.5);
}

TEST(IndexTrapLength, ThePapersEstimatorSaysWhyItCannotFit) {
  PaperTrapLengthFit f = fit_trap_length_paper({1.0, 2.0}, 10);
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.lambda_d_L));
  EXPECT_NE(f.reason.find("too few trapped rods"), std::string::npos) << f.reason;
  f = fit_trap_length_paper(std::vector<double>(6, 0.0), 10);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("surface"), std::string::npos) << f.reason;
}

// ---- critical length ----

TEST(IndexCriticalLength, TheFreeExponentFitRecoversNu) {
  const std::vector<double> L = {0.5, 0.54, 0.57, 0.6, 0.65, 0.71, 0.86, 1.0};
  for (double nu : {1.0, 1.35}) {
    const double c = 1.9, Lc = 0.47;
    std::vector<double> lam, err;
    for (double x : L) {
      lam.push_back(c / std::pow(x - Lc, nu));
      err.push_back(0.04 * lam.back());
    }
    const CriticalPowerFit f = fit_critical_power(L, lam, err);
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_NEAR(f.nu, nu, 1e-5);
    EXPECT_NEAR(f.Lstar_c, Lc, 1e-5);
    EXPECT_NEAR(f.c, c, 1e-4);
    EXPECT_GT(f.nu_err, 0);
    // The exponent-1 law on nu = 1.35 data misfits: chi2/dof far above 1.
    if (nu > 1) {
      const CriticalLengthFit one = fit_critical_length(L, lam, err);
      ASSERT_TRUE(one.ok);
      EXPECT_GT(one.chi2 / one.dof, 5.0);
    }
  }
  EXPECT_FALSE(fit_critical_power({0.6, 0.7, 0.8}, {5, 3, 2}, {0.1, 0.1, 0.1}).ok);
}

TEST(IndexCriticalLength, UnweightedFitsIgnoreTheErrorsAndScaleByTheResiduals) {
  const std::vector<double> L = {0.54, 0.57, 0.6, 0.65, 0.71, 0.86, 1.0};
  std::vector<double> lam, err, ones(L.size(), 1.0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (double x : L) {
    lam.push_back(1.1 / (x - 0.52) * (1 + 0.03 * g(rng)));
    err.push_back(1e-3);  // absurdly small: a weighted fit would follow them
  }
  CriticalLengthParams uw;
  uw.unweighted = true;
  const CriticalLengthFit a = fit_critical_length(L, lam, err, uw);
  const CriticalLengthFit b = fit_critical_length(L, lam, ones, uw);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_DOUBLE_EQ(a.Lstar_c, b.Lstar_c);
  EXPECT_DOUBLE_EQ(a.Lstar_c_err, b.Lstar_c_err);
  EXPECT_NEAR(a.Lstar_c, 0.52, 5 * a.Lstar_c_err);
  EXPECT_LT(a.Lstar_c_err, 0.05);  // from the residuals (3%), not from unit errors
}

TEST(IndexCriticalLength, ThePapersGrid) {
  for (double g : kPaperLstarGrid) EXPECT_TRUE(on_paper_grid(g)) << g;
  EXPECT_TRUE(on_paper_grid(0.5433));
  EXPECT_FALSE(on_paper_grid(0.5));
  EXPECT_FALSE(on_paper_grid(0.55));
  EXPECT_FALSE(on_paper_grid(0.43));
}

TEST(IndexCriticalLength, RecoversLstarCAndC) {
  const std::vector<double> L = {0.54, 0.57, 0.6, 0.65, 0.71, 0.86, 1.0};
  const double c = 1.1, Lc = 0.52;
  std::vector<double> lam, err;
  for (double x : L) {
    lam.push_back(c / (x - Lc));
    err.push_back(0.05 * c / (x - Lc));
  }
  CriticalLengthFit f = fit_critical_length(L, lam, err);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.Lstar_c, Lc, 1e-6);
  EXPECT_NEAR(f.c, c, 1e-6);
  EXPECT_GT(f.Lstar_c_err, 0);
  EXPECT_GT(f.c_err, 0);
  // Noisy points with their errors: recovered within the stated errors.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  int in3 = 0, in2 = 0, n = 0;
  for (int rep = 0; rep < 40; ++rep) {
    std::vector<double> y;
    for (std::size_t i = 0; i < L.size(); ++i) y.push_back(lam[i] + err[i] * g(rng));
    f = fit_critical_length(L, y, err);
    ASSERT_TRUE(f.ok) << f.reason;
    const double p1 = (f.Lstar_c - Lc) / f.Lstar_c_err, p2 = (f.c - c) / f.c_err;
    in3 += std::fabs(p1) < 3 && std::fabs(p2) < 3;
    in2 += std::fabs(p1) < 2;
    ++n;
    EXPECT_LT(f.Lstar_c, 0.54);
  }
  EXPECT_GE(in3, n - 1);
  EXPECT_GE(in2, static_cast<int>(0.8 * n));
}

TEST(IndexCriticalLength, SaysWhyItCannotFit) {
  CriticalLengthFit f = fit_critical_length({0.6, 0.8}, {5.0, 2.0}, {0.5, 0.2});
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.Lstar_c));
  EXPECT_NE(f.reason.find("too few trapping points"), std::string::npos) << f.reason;
  f = fit_critical_length({0.6, 0.8, 1.0}, {1.0, 2.0, 3.0}, {0.1, 0.1, 0.1});
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("does not decrease"), std::string::npos) << f.reason;
  // Points without a lambda (NaN) are not counted.
  f = fit_critical_length({0.6, 0.8, 1.0}, {5.0, NAN, 2.0}, {0.5, 0.2, 0.2});
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.points, 2);
}

// ---- percolation velocity ----

TEST(IndexPercolationVelocity, PooledSlopeRecoveredWithinTheJackknifeError) {
  std::mt19937_64 rng(99);
  Synth s;
  s.v = 0.2;
  s.v_spread = 0.04;
  s.noise = 0.05;
  int in2 = 0, in3 = 0, n = 0;
  for (int rep = 0; rep < 20; ++rep) {
    const TaskResult a = synthetic_task(7, 0.43, 1, 60, 30, s, rng);
    const TaskResult b = synthetic_task(7, 0.43, 2, 60, 30, s, rng);
    const PercolationVelocity f = percolation_velocity({&a, &b});
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_EQ(f.tasks, 2);
    EXPECT_EQ(f.rods, 120);
    EXPECT_FALSE(f.vp_err_is_ols);
    // The OLS error ignores that the points share rods: far smaller than the real scatter.
    EXPECT_GT(f.vp_err_V, 2 * f.vp_err_ols_V);
    const double pull = (f.vp_V - s.v) / f.vp_err_V;
    in2 += std::fabs(pull) < 2;
    in3 += std::fabs(pull) < 3;
    ++n;
  }
  EXPECT_GE(in3, n - 1);
  EXPECT_GE(in2, static_cast<int>(0.8 * n));
}

TEST(IndexPercolationVelocity, ZbarCurveStartsAtEntry) {
  std::mt19937_64 rng(3);
  Synth s;
  s.v_spread = 0;
  s.noise = 0;
  const TaskResult a = synthetic_task(7, 0.43, 1, 20, 10, s, rng);
  ZbarCurve c;
  const PercolationVelocity f = percolation_velocity({&a}, {}, &c);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.vp_V, 0.2, 1e-4);
  ASSERT_FALSE(c.tau_T.empty());
  EXPECT_LT(c.tau_T.front(), 0.06);
  for (std::size_t i = 0; i < c.tau_T.size(); ++i) {
    EXPECT_NEAR(c.z_mean_d_L[i], -0.2 * c.tau_T[i], 1e-4);
    EXPECT_LE(c.rods[i], 20);
    if (c.tau_T[i] > 0.2 && c.tau_T[i] < 9.5) EXPECT_EQ(c.rods[i], 20);
  }
}

TEST(IndexPercolationVelocity, TooFewPointsRefused) {
  std::mt19937_64 rng(4);
  Synth s;
  s.v_spread = 0;
  s.noise = 0;
  // The rods pass z = -1 (the end of the entry transient) at tau = 5 T; the run ends soon after.
  const TaskResult a = synthetic_task(7, 0.43, 1, 10, 5.5, s, rng);
  const PercolationVelocity f = percolation_velocity({&a});
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("too few points"), std::string::npos) << f.reason;
  const TaskResult b = synthetic_task(7, 0.43, 1, 10, 3.0, s, rng);  // ends inside the transient
  const PercolationVelocity g = percolation_velocity({&b});
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.reason.find("past the entry transient"), std::string::npos) << g.reason;
  const PercolationVelocity none = percolation_velocity(std::vector<const TaskResult*>{});
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.reason.find("no trajectories"), std::string::npos) << none.reason;
}

// ---- stopping distance ----

TEST(IndexStopping, RecoversTheStoppingDistance) {
  std::mt19937_64 rng(21);
  Synth s;
  s.v = 0.2;
  s.v_spread = 0.0;
  s.lambda = 6;
  s.t_d = 5;
  s.k = 1;
  s.noise = 0.01;
  const double sd_true = s.v * s.t_d / (s.k + 1);  // 0.5 d_L
  const TaskResult a = synthetic_task(7, 0.71, 1, 200, 80, s, rng);
  const TaskResult b = synthetic_task(7, 0.71, 2, 200, 80, s, rng);
  StoppingCurve c;
  const StoppingFit f = stopping_distance({&a, &b}, {}, &c);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.s_d_d_L, sd_true, 0.05);
  EXPECT_GT(f.s_d_err_d_L, 0);
  EXPECT_LT(std::fabs(f.s_d_d_L - sd_true), 3 * f.s_d_err_d_L + 0.01);
  EXPECT_NEAR(f.v_approach_V, 0.2, 0.01);
  EXPECT_NEAR(f.dt_depart_T, -5, 0.5);
  ASSERT_FALSE(c.dt_T.empty());
  // The aligned mean passes through (0, 0).
  for (std::size_t i = 0; i < c.dt_T.size(); ++i)
    if (std::fabs(c.dt_T[i]) < 1e-9) EXPECT_NEAR(c.dz_mean_d_L[i], 0, 0.01);
}

TEST(IndexStopping, SaysWhyItCannotFit) {
  std::mt19937_64 rng(22);
  Synth s;
  s.lambda = 3;
  const TaskResult a = synthetic_task(7, 0.71, 1, 3, 40, s, rng);
  StoppingFit f = stopping_distance({&a});
  EXPECT_FALSE(f.ok);
  EXPECT_TRUE(std::isnan(f.s_d_d_L));
  EXPECT_NE(f.reason.find("too few arrested rods"), std::string::npos) << f.reason;
  // Rods that never trap give nothing to align.
  Synth p;
  const TaskResult b = synthetic_task(7, 0.43, 1, 30, 20, p, rng);
  f = stopping_distance({&b});
  EXPECT_FALSE(f.ok);
}

// ---- the whole index on synthetic tasks (campaign(): index_fixtures.hpp) ----

TEST(IndexBuild, PoolsSeedsAndRecoversTheCriticalLength) {
  const StoreIndex idx = build_index(campaign().results);
  const Table* g = idx.find("groups");
  const Table* gn = idx.find("groups_n");
  const Table* t = idx.find("tasks");
  const Table* cr = idx.find("critical");
  ASSERT_TRUE(g && gn && t && cr && idx.find("excluded") && idx.find("unfitted"));
  EXPECT_EQ(t->rows, 12u);
  EXPECT_EQ(g->rows, 6u);
  EXPECT_EQ(gn->rows, 6u);  // one n per L* here
  EXPECT_EQ(idx.tasks_used, 12);
  for (std::size_t i = 0; i < g->rows; ++i) {
    EXPECT_EQ(g->find("tasks")->i[i], 2);
    EXPECT_EQ(g->find("rods")->i[i], 800);
    const double L = g->find("Lstar")->f[i];
    if (L < 0.5) {
      EXPECT_EQ(g->find("passing")->i[i], 1);
      EXPECT_TRUE(std::isnan(g->find("lambda_d_L")->f[i]));
      EXPECT_EQ(g->find("lambda_reason")->s[i], "no rod trapped");
    } else {
      EXPECT_EQ(g->find("passing")->i[i], 0);
      const double lam = 1.1 / (L - 0.52), fit = g->find("lambda_d_L")->f[i],
                   err = g->find("lambda_err_d_L")->f[i];
      EXPECT_LT(std::fabs(fit - lam), 3.5 * err)
          << "L* = " << L << ": " << fit << " +- " << err << " vs " << lam;
      EXPECT_NEAR(g->find("Z_trap_mean")->f[i], 5.0, 1e-12);
      EXPECT_EQ(g->find("Z_trap_hist")->i[i * (kMaxZ + 1) + 5], g->find("trapped")->i[i]);
    }
    EXPECT_NEAR(g->find("vp_V")->f[i], 0.2, 4 * g->find("vp_err_V")->f[i] + 0.003);
    EXPECT_NEAR(g->find("vp_collapsed")->f[i], g->find("vp_V")->f[i] / std::sqrt(7 - 4.5), 1e-12);
  }
  ASSERT_EQ(cr->rows, 1u);
  const double Lc = cr->find("Lstar_c")->f[0], Lce = cr->find("Lstar_c_err")->f[0];
  const double c = cr->find("c")->f[0], ce = cr->find("c_err")->f[0];
  EXPECT_EQ(cr->find("points")->i[0], 5);
  EXPECT_LT(std::fabs(Lc - 0.52), 3 * Lce) << Lc << " +- " << Lce;
  EXPECT_LT(std::fabs(c - 1.1), 3 * ce) << c << " +- " << ce;
  EXPECT_NEAR(cr->find("Lstar_pass_max")->f[0], 0.43, 1e-12);
  EXPECT_NEAR(cr->find("Lstar_trap_min")->f[0], 0.6, 1e-12);
  // Every NaN of the groups table is listed with its reason.
  bool listed = false;
  for (const Unfitted& u : idx.unfitted)
    listed =
        listed || (u.table == "groups" && u.quantity == "lambda" && u.reason == "no rod trapped");
  EXPECT_TRUE(listed);
}

TEST(IndexBuild, ErrorsIncludeTheBedToBedVariance) {
  // Four beds whose rods fall at 0.17, 0.19, 0.21 and 0.23 V (and trap with lambda 3 to 6):
  // within a bed 300 rods pin v_p to 3e-4 V, but the pooled v_p is uncertain by the spread of
  // the beds, sd / sqrt(4) = 0.0129 V, which the delete-one-bed jackknife of an equal-weight
  // mean gives exactly. A second group of four identical beds keeps its within-bed error, and a
  // group of one bed says so.
  std::mt19937_64 rng(11);
  std::vector<TaskResult> tasks;
  const double vs[] = {0.17, 0.19, 0.21, 0.23}, lams[] = {3, 4, 5, 6};
  for (int b = 0; b < 4; ++b) {
    Synth s;
    s.v = vs[b];
    s.v_spread = 0.005;
    s.noise = 0.002;
    s.lambda = lams[b] * 4;  // long: most rods percolate through the fitted range
    tasks.push_back(synthetic_task(7, 1.0, static_cast<std::uint64_t>(b + 1), 300, 60, s, rng));
    Synth same = s;
    same.v = 0.2;
    same.lambda = 16;
    tasks.push_back(synthetic_task(7, 0.71, static_cast<std::uint64_t>(b + 1), 300, 60, same, rng));
  }
  tasks.push_back(synthetic_task(7, 0.86, 9, 300, 60, Synth{}, rng));
  const StoreIndex idx = build_index(tasks);
  const Table* g = idx.find("groups");
  ASSERT_TRUE(g);
  bool seen_spread = false, seen_same = false, seen_one = false;
  for (std::size_t i = 0; i < g->rows; ++i) {
    const double L = g->find("Lstar")->f[i];
    const double err = g->find("vp_err_V")->f[i], within = g->find("vp_err_V_within_bed")->f[i];
    const std::string how = g->find("errors")->s[i];
    if (std::fabs(L - 1.0) < 1e-9) {
      seen_spread = true;
      double m = 0, ss = 0;
      for (double v : vs) m += v / 4;
      for (double v : vs) ss += (v - m) * (v - m);
      const double want = std::sqrt(ss / 3) / 2;
      EXPECT_NEAR(err, want, 0.15 * want) << how;
      EXPECT_LT(within, 0.1 * want);
      EXPECT_NE(how.find("jackknife over 4 beds"), std::string::npos) << how;
      EXPECT_GT(g->find("lambda_err_d_L")->f[i], g->find("lambda_err_d_L_within_bed")->f[i]);
    } else if (std::fabs(L - 0.71) < 1e-9) {
      seen_same = true;
      EXPECT_LT(err, 3 * within) << how;
      EXPECT_GE(err, within);
    } else {
      seen_one = true;
      EXPECT_EQ(how, "within-bed only (one bed)");
      EXPECT_EQ(err, within);
    }
  }
  EXPECT_TRUE(seen_spread && seen_same && seen_one);
}

TEST(IndexBuild, ThePapersInstantaneousCriterionGetsItsOwnLambda) {
  // Every rod's instantaneous criterion fires at an Exp(2.5) depth (as a bounce's turning point
  // would, whatever the rod does later): lambda_inst follows those depths, not the arrests.
  std::mt19937_64 rng(21);
  std::vector<TaskResult> tasks;
  Synth s;
  s.lambda = 8;
  tasks.push_back(synthetic_task(7, 0.71, 1, 800, 100, s, rng));
  std::exponential_distribution<double> ex(1 / 2.5);
  for (RodResult& rr : tasks[0].rods) {
    rr.inst_trap_time_T = 1;
    rr.inst_trap_depth_d_L = ex(rng);
  }
  tasks[0].rods[0].inst_trap_time_T = -1;  // one rod it never fired for
  const StoreIndex idx = build_index(tasks);
  const Table* g = idx.find("groups");
  ASSERT_TRUE(g && g->rows == 1);
  EXPECT_EQ(g->find("inst_trapped")->i[0], 799);
  EXPECT_NEAR(g->find("lambda_inst_d_L")->f[0], 2.5, 4 * 2.5 / std::sqrt(800.0));
  EXPECT_GT(g->find("lambda_d_L")->f[0], 5.0);  // the arrests' own lambda is the other one
}

TEST(IndexBuild, GroupsByFrictionAndNeverPoolsTwoMu) {
  // The campaign twice: as it is (mu = 0) and the same results labelled mu = 0.3. Each mu gets
  // its own rows, in mu order, the mu = 0 rows being exactly those of the frictionless index,
  // and its own L*_c: pooling the two would double every group's tasks.
  const std::vector<TaskResult>& base = campaign().results;
  const StoreIndex alone = build_index(base);
  std::vector<TaskResult> both = base;
  for (TaskResult r : base) {
    r.input.run.mu = 0.3;
    both.push_back(std::move(r));
  }
  const StoreIndex idx = build_index(both);
  const Table* g = idx.find("groups");
  const Table* g0 = alone.find("groups");
  const Table* cr = idx.find("critical");
  ASSERT_TRUE(g && g0 && cr);
  ASSERT_EQ(g->rows, 2 * g0->rows);
  EXPECT_EQ(idx.tasks_used, 24);
  for (std::size_t i = 0; i < g->rows; ++i) {
    const std::size_t i0 = i % g0->rows;
    EXPECT_EQ(g->find("mu")->f[i], i < g0->rows ? 0.0 : 0.3);
    EXPECT_EQ(g->find("Lstar")->f[i], g0->find("Lstar")->f[i0]);
    EXPECT_EQ(g->find("tasks")->i[i], 2);  // never pooled with the other mu
    for (const char* q : {"vp_V", "lambda_d_L", "rods", "trapped"}) {
      const Column* c = g->find(q);
      const Column* c0 = g0->find(q);
      if (c->kind == Column::Kind::F64)
        EXPECT_TRUE(c->f[i] == c0->f[i0] || (std::isnan(c->f[i]) && std::isnan(c0->f[i0]))) << q;
      else
        EXPECT_EQ(c->i[i], c0->i[i0]) << q;
    }
  }
  ASSERT_EQ(cr->rows, 2u);
  EXPECT_EQ(cr->find("mu")->f[0], 0.0);
  EXPECT_EQ(cr->find("mu")->f[1], 0.3);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(cr->find("Lstar_c")->f[k], alone.find("critical")->find("Lstar_c")->f[0]);
  EXPECT_EQ(idx.find("groups_n")->rows, 2 * alone.find("groups_n")->rows);
  EXPECT_EQ(idx.find("tasks")->find("mu")->f[12], 0.3);
}
