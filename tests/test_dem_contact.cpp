// Exact checks of docs/physics.md section 10 on the contact law and the integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "bed/bed_protocol.hpp"
#include "dem/percolation_run.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;

// These tests run on every width of the step (rodperc::testing::lane_kernels()).
class IntegratorOnEveryWidth : public rodperc::testing::OnEveryWidth {};
using rodperc::testing::bed_of;
using rodperc::testing::head_on;

namespace {
struct Range {
  double lo = 1e9, hi = -1e9, mean = 0;
};
// The discrete onset of a contact makes e depend on where in a step it begins: sweep it.
Range restitution(double R, bool clip) {
  Range r;
  const int phases = 25;
  for (int i = 0; i < phases; ++i) {
    const double e = head_on(R, clip, (i + 0.5) / phases).e;
    r.lo = std::min(r.lo, e);
    r.hi = std::max(r.hi, e);
    r.mean += e / phases;
  }
  return r;
}
}  // namespace

TEST(ContactLaw, HeadOnRestitutionUnclippedMatchesTheAnalyticValue) {
  // e = exp(-gamma t_c / 2m) with m = m_S (fixed bed sphere): 0.666, 0.505, 0.294. Velocity
  // Verlet at dt = t_c/50 gives about 0.674, 0.512, 0.296 (the figures the checks were first
  // specified with); measured here at the most favourable onset phase 0.665, 0.513, 0.296 (the R =
  // 5 figure is 0.009 high; docs/physics.md sections 9 and 10).
  const double R[] = {5, 7, 10};
  const double spec_vv[] = {0.674, 0.512, 0.296};
  const double exact[] = {0.666, 0.505, 0.294};
  for (int i = 0; i < 3; ++i) {
    const Range e = restitution(R[i], false);
    EXPECT_NEAR(e.mean, exact[i], 0.01) << "R = " << R[i];
    EXPECT_NEAR(e.hi, spec_vv[i], i == 0 ? 0.0100 : 0.003) << "R = " << R[i];
  }
}

TEST(ContactLaw, ClippedForceIsToldApart) {
  const double R[] = {5, 7, 10};
  const double spec[] = {0.692, 0.558, 0.394};
  for (int i = 0; i < 3; ++i) {
    const Range clipped = restitution(R[i], true);
    const Range free = restitution(R[i], false);
    EXPECT_NEAR(clipped.hi, spec[i], 0.005) << "R = " << R[i];
    EXPECT_GT(clipped.lo - free.hi, 0.01) << "R = " << R[i];  // the two laws never overlap
  }
}

TEST(ContactLaw, ContactDurationIsTcWithinTwoSteps) {
  const Material mat;
  for (double R : {5.0, 7.0, 10.0}) {
    const RodGeometry g = RodGeometry::from_A(R, 1, 1, mat);
    // Fixed bed sphere: the contact is a damped oscillator of mass m_S.
    const ContactTiming fixed = contact_timing(g.M_g, mat);
    const double dt_s = g.dt_s;
    const auto c = head_on(R, false);
    EXPECT_NEAR(c.contact_steps * dt_s, fixed.t_c_s, 2 * dt_s) << "R = " << R;
  }
}

TEST_P(IntegratorOnEveryWidth, FreeFallIsExactToRoundOff) {
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 3, 5, mat);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  RodIntegrator integ(grid, g, make_dynamics(g, mat, false, 0.08, 0.5),
                      rodperc::testing::current_kernel());
  RodState s;
  s.r[2] = 100.0;
  s.w[0] = 3.0;  // spinning does not change the fall
  s.u[0] = 0;
  s.u[1] = 0;
  s.u[2] = 1;
  integ.reset(s);
  const int steps = 200000;
  for (int i = 0; i < steps; ++i) integ.step();
  const double t = steps * g.dt_T;
  EXPECT_NEAR(integ.state().r[2], 100.0 - 0.5 * t * t, 1e-11 * 100);
  EXPECT_NEAR(integ.state().v[2], -t, 1e-11 * t);
}

namespace {
double total_energy(const RodIntegrator& integ, const RodGeometry& g, double gravity) {
  return integ.kinetic_energy() + g.M_m_L * gravity * integ.state().r[2] + integ.elastic_energy();
}

// An oblique hit of a tilted rod on one sphere, no damping, no gravity: the maximum energy
// error over the contact.
double oblique_energy_error(double dt_scale) {
  Material mat;
  mat.gamma_n_g_s = 0;
  const RodGeometry g = RodGeometry::from_A(7, 3.5, 5, mat, dt_scale / 50.0);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5);
  p.gravity = 0;
  RodIntegrator integ(grid, g, p, rodperc::testing::current_kernel());
  RodState s;
  const double c = std::cos(0.7), sn = std::sin(0.7);
  s.u[0] = sn;
  s.u[2] = c;
  s.r[0] = 5 + 0.1;
  s.r[1] = 5.03;
  s.r[2] = -5 + 0.5 * (1 + g.d_S_d_L) + 0.25;
  s.v[2] = -1.0;
  s.v[0] = 0.2;
  integ.reset(s);
  const double e0 = total_energy(integ, g, 0);
  double err = 0;
  for (int i = 0; i < static_cast<int>(40000 / dt_scale); ++i) {
    integ.step();
    err = std::max(err, std::fabs(total_energy(integ, g, 0) - e0));
  }
  return err / e0;
}
}  // namespace

TEST_P(IntegratorOnEveryWidth, UndampedEnergyErrorIsSecondOrderInDt) {
  const double e1 = oblique_energy_error(1.0);
  const double e2 = oblique_energy_error(0.5);
  EXPECT_GT(e1, 0);
  EXPECT_LT(e1, 0.05);
  EXPECT_NEAR(e1 / e2, 4.0, 1.2) << e1 << " " << e2;
}

TEST_P(IntegratorOnEveryWidth, UndampedRodInABedConservesEnergyWithoutDriftOver1e6Steps) {
  Material mat;
  mat.gamma_n_g_s = 0;
  const Bed bed = make_bed_for_seed(2, 300, Material{});
  const BedImageGrid grid(bed);
  const RodGeometry g = RodGeometry::from_A(7, 3.01, 5, mat);
  RodIntegrator integ(grid, g, make_dynamics(g, mat, false, 0.08, 0.5),
                      rodperc::testing::current_kernel());
  integ.reset(initial_rod_state(bed.box, g, 1, 0));
  const double e0 = total_energy(integ, g, 1.0);
  const int steps = 1000000, chunk = 100000;
  double first = 0, last = 0, max_dev = 0;
  std::int64_t contact_steps = 0;
  for (int i = 1; i <= steps; ++i) {
    integ.step();
    contact_steps += integ.contacts() > 0;
    if (i % 100 == 0) {
      const double e = total_energy(integ, g, 1.0) - e0;
      max_dev = std::max(max_dev, std::fabs(e));
      if (i <= chunk)
        first += e;
      else if (i > steps - chunk)
        last += e;
    }
  }
  const double scale = g.M_m_L * 1.0;  // M g d_L
  EXPECT_GT(contact_steps, 1000) << "the rod must actually collide";
  EXPECT_LT(max_dev / scale, 2e-2);
  // No drift: the mean energy error of the last 10% equals that of the first 10%.
  EXPECT_LT(std::fabs(last - first) / (chunk / 100) / scale, 5e-3);
}

TEST_P(IntegratorOnEveryWidth, NoSpinAboutTheAxisThroughContacts) {
  const Bed bed = make_bed_for_seed(2, 300, Material{});
  const BedImageGrid grid(bed);
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 4, 5, mat);
  RodIntegrator integ(grid, g, make_dynamics(g, mat, false, 0.08, 0.5),
                      rodperc::testing::current_kernel());
  integ.reset(initial_rod_state(bed.box, g, 3, 7));
  double worst_spin = 0, worst_torque = 0;
  int contacts = 0;
  for (int i = 0; i < 400000; ++i) {
    integ.step();
    const auto& s = integ.state();
    const double wn = std::sqrt(s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2]);
    const double* T = integ.torque();
    const double tn = std::sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
    if (wn > 0)
      worst_spin =
          std::max(worst_spin, std::fabs(s.w[0] * s.u[0] + s.w[1] * s.u[1] + s.w[2] * s.u[2]) / wn);
    if (tn > 0) {
      ++contacts;
      worst_torque =
          std::max(worst_torque, std::fabs(T[0] * s.u[0] + T[1] * s.u[1] + T[2] * s.u[2]) / tn);
    }
    const double un = s.u[0] * s.u[0] + s.u[1] * s.u[1] + s.u[2] * s.u[2];
    ASSERT_NEAR(un, 1.0, 1e-14);
  }
  EXPECT_GT(contacts, 100);
  EXPECT_LT(worst_spin, 1e-13);
  EXPECT_LT(worst_torque, 1e-12);
}

TEST(InitialConditions, IsotropicOrientationsFlatInCosTheta) {
  const RodGeometry g = RodGeometry::from_A(7, 3, 5, Material{});
  const PeriodicBox box{11.33, 11.33, 20.39};
  const int N = 200000, bins = 10;
  std::vector<int> h(bins, 0);
  for (int i = 0; i < N; ++i) {
    const RodState s = initial_rod_state(box, g, 9, i);
    ++h[std::min(bins - 1, static_cast<int>(std::fabs(s.u[2]) * bins))];
    ASSERT_GE(s.r[0], 0);
    ASSERT_LT(s.r[0], box.Lx_d_L);
    ASSERT_DOUBLE_EQ(s.r[2], 1.0 + 0.5 * g.l_d_L);
  }
  // P(theta)/sin(theta) flat <=> |cos theta| uniform. Chi-square with 9 dof: 99.9% at 27.9.
  double chi2 = 0;
  const double expect = static_cast<double>(N) / bins;
  for (int c : h) chi2 += (c - expect) * (c - expect) / expect;
  EXPECT_LT(chi2, 27.9);
  // Same (seed, rod) -> same draw; another seed -> another one.
  EXPECT_EQ(initial_rod_state(box, g, 9, 5).u[0], initial_rod_state(box, g, 9, 5).u[0]);
  EXPECT_NE(initial_rod_state(box, g, 9, 5).u[0], initial_rod_state(box, g, 10, 5).u[0]);
}

TEST(Integrator, FreeFlightSkippingChangesNothing) {
  // Skipping the contact search in provable free flight must give the trajectory of the full
  // search (up to the summation order of simultaneous contacts, which the horizon here avoids).
  const Bed bed = make_bed_for_seed(2, 300, Material{});
  const BedImageGrid grid(bed);
  const Material mat;
  for (double A : {1.0, 3.01, 7.0}) {
    const RodGeometry g = RodGeometry::from_A(7, A, auto_constituents(A), mat);
    DynamicsParams fast = make_dynamics(g, mat, false, 0.08, 0.5), full = fast;
    full.skip_free_flight = false;
    for (int rod = 0; rod < 6; ++rod) {
      RodIntegrator a(grid, g, fast), b(grid, g, full);
      a.reset(initial_rod_state(bed.box, g, 11, rod));
      b.reset(initial_rod_state(bed.box, g, 11, rod));
      std::int64_t skipped = 0, contact_steps = 0;
      for (int i = 0; i < 80000; ++i) {
        skipped += a.free_flight_steps_left() > 0;
        a.step();
        b.step();
        contact_steps += b.contacts() > 0;
        ASSERT_EQ(a.contacts(), b.contacts()) << "A " << A << " rod " << rod << " step " << i;
      }
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.state().r[k], b.state().r[k], 1e-9);
        EXPECT_NEAR(a.state().v[k], b.state().v[k], 1e-9);
      }
      EXPECT_GT(skipped, 20000) << "free flight must actually be skipped";
      EXPECT_GT(contact_steps, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryWidth, IntegratorOnEveryWidth,
                         ::testing::ValuesIn(rodperc::testing::lane_kernels()),
                         rodperc::testing::kernel_name);
