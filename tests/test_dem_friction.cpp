// Friction (docs/physics.md sections 3.1 and 4.1): the tangential spring-dashpot with its
// Coulomb limit and history, the full rigid-body rotation, and mu = 0 as the frictionless model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "bed/bed_protocol.hpp"
#include "dem/percolation_run.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;

// These tests run on every width of the step (rodperc::testing::lane_kernels()).
class FrictionOnEveryWidth : public rodperc::testing::OnEveryWidth {};
using rodperc::testing::bed_of;

namespace {

constexpr double kPi = std::numbers::pi;

double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// ---- Static friction: a rod lying in two grooves ---------------------------------------------
// A rod (R = 7, A = 11, n = 11: l = 1.57 d_L) with its axis u tilted by phi from the horizontal
// rests with each end constituent in the groove between two fixed bed spheres. Each groove's
// contact normals are n = cos(beta) e_perp +- sin(beta) y, with e_perp the up-normal of the axis
// in the vertical plane: every normal is perpendicular to u, so the tangent planes contain u.
// Along u: sum F_t = M g sin(phi); normal to u in the vertical plane: cos(beta) sum |F_n| =
// M g cos(phi) (the lateral parts cancel). The friction torques about y are balanced by a load
// shift between the ends, which leaves sum |F_n| unchanged, and every contact point moves the
// same along u in a rigid motion, so the contacts stick together or the rod slides:
//   stick  <=>  mu >= mu_c = tan(phi) cos(beta).
struct Groove {
  RodGeometry g;
  Bed bed;
  RodState s;
  double mu_c;
};

Groove groove(double phi, double beta, const Material& mat) {
  Groove gr{RodGeometry::from_A(7, 11, 11, mat), {}, {}, std::tan(phi) * std::cos(beta)};
  const RodGeometry& g = gr.g;
  const double u[3] = {std::cos(phi), 0, std::sin(phi)};
  const double ep[3] = {-std::sin(phi), 0, std::cos(phi)};
  const double r[3] = {5, 5, -3};
  const double reach = 0.5 * (1 + g.d_S_d_L);
  // The static overlap of an even load (4 contacts).
  const double alpha0 = g.M_m_L * std::cos(phi) / (4 * std::cos(beta) * mat.k_n_reduced());
  std::vector<std::array<double, 3>> centres;
  for (int k : {0, g.n - 1}) {
    const double s = g.offsets_d_L[k];
    for (double side : {-1.0, 1.0}) {
      std::array<double, 3> X;
      for (int c = 0; c < 3; ++c) {
        const double n = std::cos(beta) * ep[c] + (c == 1 ? side * std::sin(beta) : 0.0);
        X[c] = r[c] + s * u[c] - (reach - alpha0) * n;
      }
      centres.push_back(X);
    }
  }
  gr.bed = bed_of({10, 10, 10}, centres);
  for (int c = 0; c < 3; ++c) {
    gr.s.r[c] = r[c];
    gr.s.u[c] = u[c];
  }
  return gr;
}

struct Rest {
  double slide_d_L;     // displacement of the centre along u (negative: down the slope)
  int contacts;         // at the end
  int sliding;          // contacts at the Coulomb limit at the end
  std::int64_t builds;  // candidate-list builds
};

Rest rest_in_grooves(const Groove& gr, double mu, double t_T, double skin_d_L = 0.08) {
  const Material mat;
  const BedImageGrid grid(gr.bed);
  RodIntegrator integ(grid, gr.g, make_dynamics(gr.g, mat, false, skin_d_L, 0.5, mu),
                      rodperc::testing::current_kernel());
  integ.reset(gr.s);
  const auto steps = static_cast<std::int64_t>(t_T / gr.g.dt_T);
  for (std::int64_t i = 0; i < steps; ++i) integ.step();
  double d[3];
  for (int c = 0; c < 3; ++c) d[c] = integ.state().r[c] - gr.s.r[c];
  return {dot(d, gr.s.u), integ.contacts(), integ.sliding_contacts(), integ.candidates().builds};
}

// ---- A sphere dropped on a fixed sphere off-centre -------------------------------------------
// Sphere (mass M, radius a, I = 2/5 M a^2) at speed V straight down onto a fixed sphere, the
// contact normal at angle theta from the vertical: V_n = V cos(theta), V_t = V sin(theta). No
// damping (gamma_n = gamma_t = 0), k_t = 2/7 k_n. The contact point's tangential motion has the
// mass m_t = (1/M + a^2/I)^-1 = 2/7 M, so omega_t^2 = k_t / m_t = k_n / M = omega_n^2: while it
// sticks, F_t / F_n = (k_t V_t) / (k_n V_n) = 2/7 tan(theta) at every instant, and the contact
// point's tangential velocity is reversed when the contact ends. Hence, with a fixed normal
// (the sphere moves 1e-3 d_L during the contact):
//   mu >= 2/7 tan(theta):  sticks throughout, J_t = 2 m_t V_t = 4/7 M V_t,
//   mu <  2/7 tan(theta):  slides throughout (slip lasts while V_t - 7/2 mu V_n (1 - cos wt) >
//                          7/2 mu V_n cos wt, i.e. V_t > 7/2 mu V_n), J_t = mu J_n = 2 mu M V_n,
// and the spin after the bounce is omega = a J_t / I about n x t (t: the initial slip direction).
// Tolerance 2%: the overlap (alpha/a ~ 1%) shortens the lever arm and the onset of the contact
// falls inside a step.
struct Bounce {
  double J_n, J_t, omega_y, omega_other;  // impulses [m_L V], spin [1/T]
  double sliding_fraction;                // steps at the Coulomb limit / steps in contact
  double M, a, I;
};

Bounce drop_on_sphere(double theta, double mu, double V = 1.0) {
  Material mat;
  mat.gamma_n_g_s = 0;
  const RodGeometry g = RodGeometry::from_A(7, 1, 1, mat);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5, mu, 2.0 / 7.0, 0.0);
  p.gravity = 0;
  RodIntegrator integ(grid, g, p, rodperc::testing::current_kernel());
  const double reach = 0.5 * (1 + g.d_S_d_L);
  RodState s;
  s.r[0] = 5 + reach * std::sin(theta);
  s.r[1] = 5;
  s.r[2] = -5 + reach * std::cos(theta) + 10.37 * g.dt_T * V;
  s.v[2] = -V;
  integ.reset(s);
  bool touched = false;
  int in_contact = 0, sliding = 0;
  for (int i = 0; i < 100000; ++i) {
    integ.step();
    if (integ.contacts() > 0) {
      touched = true;
      ++in_contact;
      sliding += integ.sliding_contacts();
    } else if (touched) {
      break;
    }
  }
  const double n0[3] = {std::sin(theta), 0, std::cos(theta)};
  const double t0[3] = {std::cos(theta), 0, -std::sin(theta)};  // initial slip direction
  double dp[3];
  for (int c = 0; c < 3; ++c) dp[c] = g.M_m_L * (integ.state().v[c] - s.v[c]);
  const double* w = integ.state().w;
  return {dot(dp, n0),
          -dot(dp, t0),
          w[1],
          std::hypot(w[0], w[2]),
          static_cast<double>(sliding) / in_contact,
          g.M_m_L,
          0.5 * g.d_S_d_L,
          g.I_par_m_L_d_L2};
}

double total_energy(const RodIntegrator& integ, const RodGeometry& g, double gravity) {
  return integ.kinetic_energy() + g.M_m_L * gravity * integ.state().r[2] + integ.elastic_energy();
}

}  // namespace

TEST(Friction, AxialInertiaOfBothMassModels) {
  const Material mat;
  const RodGeometry cyl = RodGeometry::from_A(7, 3.01, 5, mat);
  const double d_S = cyl.d_S_d_L;
  const double M_cyl = kPi / 4 * d_S * d_S * cyl.l_d_L * 6 / kPi;  // in m_L (same density)
  EXPECT_NEAR(cyl.I_par_m_L_d_L2, M_cyl * d_S * d_S / 8, 1e-15);
  const RodGeometry sph = RodGeometry::from_A(7, 3.01, 5, mat, 1.0 / 50, {true, true});
  const double m_S = d_S * d_S * d_S;
  EXPECT_NEAR(sph.I_par_m_L_d_L2, 5 * m_S * d_S * d_S / 10, 1e-15);
  const RodGeometry ball = RodGeometry::from_A(7, 1, 1, mat);
  EXPECT_EQ(ball.I_par_m_L_d_L2, ball.I_perp_m_L_d_L2);
}

TEST_P(FrictionOnEveryWidth, RodInGroovesSticksAboveTheComputedThresholdAndSlidesBelow) {
  const Material mat;
  for (const auto& [phi_deg, beta_deg] : {std::pair{20.0, 30.0}, std::pair{12.0, 45.0}}) {
    const Groove gr = groove(phi_deg * kPi / 180, beta_deg * kPi / 180, mat);
    SCOPED_TRACE("phi = " + std::to_string(phi_deg) + " deg, beta = " + std::to_string(beta_deg) +
                 " deg, mu_c = " + std::to_string(gr.mu_c));
    const Rest stick = rest_in_grooves(gr, 1.1 * gr.mu_c, 2.0);
    EXPECT_EQ(stick.contacts, 4);
    EXPECT_EQ(stick.sliding, 0);
    EXPECT_LT(std::fabs(stick.slide_d_L), 1e-3);
    const Rest slide = rest_in_grooves(gr, 0.9 * gr.mu_c, 2.0);
    EXPECT_LT(slide.slide_d_L, -0.02);  // down the slope
    // Without friction it slides faster.
    const Rest free = rest_in_grooves(gr, 1e-9, 2.0);
    EXPECT_LT(free.slide_d_L, slide.slide_d_L);
  }
}

TEST_P(FrictionOnEveryWidth, SpringHistorySurvivesCandidateListRebuilds) {
  // A sliding rod crosses the skin many times with a small skin: the springs carried across the
  // rebuilds give the same motion as one list that never needs rebuilding (to round-off; a lost
  // spring would restart from zero and stick for a step).
  const Material mat;
  const Groove gr = groove(20 * kPi / 180, 30 * kPi / 180, mat);
  const Rest small = rest_in_grooves(gr, 0.9 * gr.mu_c, 1.0, 0.004);
  const Rest large = rest_in_grooves(gr, 0.9 * gr.mu_c, 1.0, 0.5);
  EXPECT_LT(small.slide_d_L, -0.01);
  EXPECT_GT(small.builds, 5);
  EXPECT_EQ(large.builds, 1);
  // Bitwise here (the four contacts keep their order); a dropped spring moves it by 1e-8.
  EXPECT_NEAR(small.slide_d_L, large.slide_d_L, 1e-12 * std::fabs(large.slide_d_L));
}

TEST_P(FrictionOnEveryWidth, OffCentreBounceMatchesTheLinearSpringAnalysis) {
  for (double theta_deg : {20.0, 35.0}) {
    const double th = theta_deg * kPi / 180;
    const double mu_star = 2.0 / 7.0 * std::tan(th);  // stick / slide limit
    for (double f : {0.5, 0.9, 1.1, 3.0}) {
      const double mu = f * mu_star;
      const Bounce b = drop_on_sphere(th, mu);
      SCOPED_TRACE("theta = " + std::to_string(theta_deg) +
                   " deg, mu / mu* = " + std::to_string(f));
      const double Vn = std::cos(th), Vt = std::sin(th);
      EXPECT_NEAR(b.J_n, 2 * b.M * Vn, 0.01 * 2 * b.M * Vn);  // elastic normal bounce
      const bool sticks = mu >= mu_star;
      const double J_t = sticks ? 4.0 / 7.0 * b.M * Vt : 2 * mu * b.M * Vn;
      EXPECT_NEAR(b.J_t, J_t, 0.02 * J_t);
      EXPECT_NEAR(b.omega_y, b.a * J_t / b.I, 0.02 * b.a * J_t / b.I);
      EXPECT_LT(std::fabs(b.omega_other), 1e-9 * std::fabs(b.omega_y));
      if (sticks)
        EXPECT_LT(b.sliding_fraction, f > 2 ? 0.05 : 0.2);  // the onset step may slip
      else
        EXPECT_GT(b.sliding_fraction, 0.9);
    }
  }
}

TEST_P(FrictionOnEveryWidth, EnergyNeverGrowsInAFrictionalCollision) {
  // Oblique hits of a spinning, tilted rod on one bed sphere, no gravity: the energy after the
  // contact is below the energy before, damped or not (undamped: friction alone dissipates; the
  // tolerance is the velocity-Verlet shadow-energy error, measured 1e-5 here).
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> U(-1, 1);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  for (bool damped : {true, false}) {
    Material mat;
    if (!damped) mat.gamma_n_g_s = 0;
    const RodGeometry g = RodGeometry::from_A(7, 3.5, 5, mat);
    for (int trial = 0; trial < 12; ++trial) {
      const double mu = 0.1 + 0.9 * (trial % 4) / 3.0;
      DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5, mu, 2.0 / 7.0, damped ? 0.5 : 0.0);
      p.gravity = 0;
      RodIntegrator integ(grid, g, p, rodperc::testing::current_kernel());
      RodState s;
      const double tilt = 0.3 + 0.5 * (U(rng) + 1);
      s.u[0] = std::sin(tilt);
      s.u[2] = std::cos(tilt);
      s.r[0] = 5 + 0.15 * U(rng);
      s.r[1] = 5 + 0.15 * U(rng);
      s.r[2] = -5 + 0.5 * (1 + g.d_S_d_L) + 0.5 * g.l_d_L + 0.02;
      s.v[0] = 0.5 * U(rng);
      s.v[1] = 0.5 * U(rng);
      s.v[2] = -1.0;
      for (int c = 0; c < 3; ++c) s.w[c] = 3 * U(rng);
      integ.reset(s);
      ASSERT_EQ(integ.contacts(), 0);
      const double e0 = total_energy(integ, g, 0);
      bool touched = false;
      double e_max = e0;
      int i = 0;
      for (; i < 200000; ++i) {
        integ.step();
        e_max = std::max(e_max, total_energy(integ, g, 0));
        if (integ.contacts() > 0)
          touched = true;
        else if (touched && integ.free_flight_steps_left() > 100)
          break;
      }
      ASSERT_TRUE(touched) << trial;
      const double e1 = total_energy(integ, g, 0);
      SCOPED_TRACE("damped " + std::to_string(damped) + " trial " + std::to_string(trial));
      if (damped)
        EXPECT_LT(e1, e0);
      else
        EXPECT_LT(e1, e0 * (1 + 1e-4));
      EXPECT_LT(e_max, e0 * (1 + 0.05));  // within the contact: the Verlet fluctuation only
    }
  }
}

TEST_P(FrictionOnEveryWidth, FreeRotationConservesEnergyAndTheAxisNormOver1e6Steps) {
  // A spinning and tumbling rod far from the bed: the exact symmetric-top rotor keeps |u| = 1
  // (one Newton step a step), L, omega_par and the rotational energy, on the fast free-flight
  // path and on the full step alike.
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 3.01, 5, mat);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  for (bool fast : {true, false}) {
    DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5, 0.5);
    p.gravity = 0;
    p.skip_free_flight = fast;
    RodIntegrator integ(grid, g, p, rodperc::testing::current_kernel());
    RodState s;
    s.r[0] = 5;
    s.r[1] = 5;
    s.r[2] = 3;
    const double tilt = 0.6;
    s.u[0] = std::sin(tilt);
    s.u[1] = 0;
    s.u[2] = std::cos(tilt);
    s.w[0] = 2.0;
    s.w[1] = -1.5;
    s.w[2] = 40.0;  // a fast spin about (near) the axis
    integ.reset(s);
    const double e0 = integ.kinetic_energy();
    const double wp0 = dot(s.w, s.u);
    auto L = [&](const RodState& q) {
      const double wp = dot(q.w, q.u);
      std::array<double, 3> l;
      for (int c = 0; c < 3; ++c)
        l[c] = g.I_perp_m_L_d_L2 * (q.w[c] - wp * q.u[c]) + g.I_par_m_L_d_L2 * wp * q.u[c];
      return l;
    };
    const auto L0 = L(s);
    double max_de = 0, max_dn = 0;
    double u_turn = 0;
    for (int i = 0; i < 1000000; ++i) {
      integ.step();
      if (i % 1000 == 0) {
        const RodState& q = integ.state();
        max_de = std::max(max_de, std::fabs(integ.kinetic_energy() - e0) / e0);
        max_dn = std::max(max_dn, std::fabs(std::sqrt(dot(q.u, q.u)) - 1));
        u_turn = std::max(u_turn, std::fabs(q.u[2] - s.u[2]));
      }
    }
    const RodState& q = integ.state();
    SCOPED_TRACE(fast ? "free-flight path" : "full step");
    EXPECT_LT(max_de, 1e-10);
    EXPECT_LT(max_dn, 1e-13);
    EXPECT_NEAR(dot(q.w, q.u), wp0, 1e-9 * std::fabs(wp0));
    const auto L1 = L(q);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(L1[c], L0[c], 1e-10 * std::hypot(L0[0], L0[1], L0[2]));
    EXPECT_GT(u_turn, 0.1);  // the axis did precess
    EXPECT_EQ(integ.contacts(), 0);
  }
}

namespace {
const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 300, Material{});
  return bed;
}

TaskInput small_task(double mu) {
  TaskInput in;
  in.size_ratio = 7;
  in.A = 0.71 * 7;
  in.n = kAutoN;
  in.seed = 3;
  in.run.n_rods = 12;
  in.run.t_end_T = 8;
  in.run.trace_rods = 12;
  in.run.mu = mu;
  return in;
}
}  // namespace

TEST(Friction, MuZeroIsTheFrictionlessPathBitForBit) {
  // The tangential ratios are read only when mu > 0: mu = 0 with other ratios is the default
  // (frictionless) task, rod results and trajectories bitwise.
  TaskInput other = small_task(0);
  other.run.kt_ratio = 1.0;
  other.run.gammat_ratio = 0.0;
  const TaskResult a = run_task(small_bed(), small_task(0));
  const TaskResult b = run_task(small_bed(), other);
  ASSERT_EQ(a.rods.size(), b.rods.size());
  for (std::size_t i = 0; i < a.rods.size(); ++i)
    EXPECT_EQ(std::memcmp(&a.rods[i], &b.rods[i], sizeof(RodResult)), 0) << i;
  EXPECT_EQ(a.traj_z_d_L, b.traj_z_d_L);
  EXPECT_EQ(a.traj_theta_deg, b.traj_theta_deg);
  EXPECT_EQ(a.traj_vz_V, b.traj_vz_V);
  EXPECT_EQ(a.trace_x_d_L, b.trace_x_d_L);
  EXPECT_EQ(a.trace_uz, b.trace_uz);
  EXPECT_EQ(std::memcmp(&a.perc, &b.perc, sizeof(PercolatingStats)), 0);
  EXPECT_EQ(a.rod_steps, b.rod_steps);
}

TEST(Friction, AFrictionalTaskRunsAndDiffersFromTheFrictionlessOne) {
  const TaskResult a = run_task(small_bed(), small_task(0));
  const TaskResult f = run_task(small_bed(), small_task(0.5));
  ASSERT_EQ(f.status, "done") << f.failure_reason;
  ASSERT_EQ(f.rods.size(), a.rods.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.rods.size(); ++i) {
    EXPECT_TRUE(std::isfinite(f.rods[i].final_z_d_L));
    differ += f.rods[i].final_z_d_L != a.rods[i].final_z_d_L;
  }
  EXPECT_GT(differ, 0);
  for (float z : f.traj_z_d_L) ASSERT_TRUE(std::isfinite(z));
  // Before any contact the two are the same free fall.
  EXPECT_EQ(f.traj_z_d_L[1], a.traj_z_d_L[1]);
}

INSTANTIATE_TEST_SUITE_P(EveryWidth, FrictionOnEveryWidth,
                         ::testing::ValuesIn(rodperc::testing::lane_kernels()),
                         rodperc::testing::kernel_name);
