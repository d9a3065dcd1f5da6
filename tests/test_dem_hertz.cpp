// The Hertz law (docs/physics.md section 3.2) against its exact results, on every width of the
// step: the undamped head-on contact time against the closed form (and t_c ~ v^-1/5), the damped
// contact time and restitution against the 1-D contact equation integrated here, independently
// of rodperc, and the energy of an undamped collision.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dem/rod_integrator.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;
using rodperc::testing::bed_of;

namespace {

// 2 int_0^1 dx / sqrt(1 - x^(5/2)) = 2 Gamma(7/5) Gamma(1/2) / Gamma(9/10): the undamped Hertz
// contact lasts this many times alpha_max / v.
constexpr double kHertzTimeFactor = 2.9432751843247043;

struct Outcome {
  double t_c_T;  // steps in contact x dt, the first and last step interpolated
  double e;      // v_out / v_in
  double peak_energy_error;
};

// A sphere (n = 1) hits a fixed bed sphere of d_L head-on at speed v, without gravity.
Outcome collide(const LaneKernel& kernel, const Material& mat, double v, double dt_fraction,
                const RodGeometry** geom_out = nullptr) {
  static thread_local RodGeometry g;
  g = RodGeometry::from_A(7, 1, 1, mat, dt_fraction, {}, ContactModel::Hertz);
  if (geom_out) *geom_out = &g;
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5);
  p.gravity = 0;
  RodIntegrator integ(grid, g, p, kernel);
  RodState s;
  s.r[0] = 5;
  s.r[1] = 5;
  const double reach = 0.5 * (1 + g.d_S_d_L);
  s.r[2] = -5 + reach + 3.3 * v * g.dt_T;  // touches after 3.3 steps
  s.v[2] = -v;
  integ.reset(s);
  const double e0 = integ.kinetic_energy();
  double t_in = -1, t_out = -1, worst = 0;
  double gap_prev = s.r[2] - (-5) - reach;
  for (int i = 1; i < 10000000 && t_out < 0; ++i) {
    integ.step();
    const double gap = integ.state().r[2] - (-5) - reach;  // -overlap
    // Contact begins and ends where the overlap crosses zero: interpolated within the step.
    if (t_in < 0 && gap < 0) t_in = (i - 1 + gap_prev / (gap_prev - gap)) * g.dt_T;
    if (t_in >= 0 && gap >= 0) t_out = (i - 1 + gap_prev / (gap_prev - gap)) * g.dt_T;
    if (integ.contacts() > 0)
      worst = std::max(worst, std::fabs(integ.kinetic_energy() + integ.elastic_energy() - e0) / e0);
    gap_prev = gap;
  }
  return {t_out - t_in, integ.state().v[2] / v, worst};
}

// The 1-D contact equation m x'' = -sqrt(x / x_ref) (k x + gamma x') from x = 0, x' = v,
// integrated with RK4 at a step of 1e-5 of the Hooke period: (t_c, v_out / v_in).
std::pair<double, double> contact_equation(double m, double k, double gamma, double x_ref,
                                           double v) {
  auto a = [&](double x, double xd) {
    return -std::sqrt(std::max(x, 0.0) / x_ref) * (k * x + gamma * xd) / m;
  };
  const double h = 1e-5 * 3.141592653589793 * std::sqrt(m / k);
  double x = 0, xd = v, t = 0;
  for (;;) {
    const double a1 = a(x, xd);
    const double a2 = a(x + 0.5 * h * xd, xd + 0.5 * h * a1);
    const double a3 = a(x + 0.5 * h * (xd + 0.5 * h * a1), xd + 0.5 * h * a2);
    const double a4 = a(x + h * (xd + 0.5 * h * a2), xd + h * a3);
    const double xn = x + h * (xd + h / 6.0 * (a1 + a2 + a3));
    const double xdn = xd + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (t > 0 && xn <= 0) {
      const double f = x / (x - xn);
      return {t + f * h, -(xd + f * (xdn - xd)) / v};
    }
    x = xn;
    xd = xdn;
    t += h;
  }
}

class Hertz : public ::testing::TestWithParam<LaneKernel> {};

std::string kernel_name(const ::testing::TestParamInfo<LaneKernel>& info) { return info.param.isa; }

TEST_P(Hertz, UndampedContactTimeIsTheClosedFormAndScalesAsVToTheMinusOneFifth) {
  Material mat;
  mat.gamma_n_g_s = 0;
  double t_prev = 0, v_prev = 0;
  for (double v : {0.25, 1.0, 4.0}) {
    const RodGeometry* g = nullptr;
    const Outcome o = collide(GetParam(), mat, v, 0.002, &g);
    // K alpha^(3/2) with K = k_n / sqrt(alpha_ref) (a bed sphere of d_L: R_eff = R_ref), m the
    // sphere's mass: alpha_max = (5 m v^2 / (4 K))^(2/5).
    const double k_n = mat.k_n_reduced();
    const double alpha_ref = std::sqrt((g->contact.m_eff_g / mat.m_L_g()) / k_n);  // V = 1
    const double K = k_n / std::sqrt(alpha_ref);
    const double alpha_max = std::pow(5.0 * g->M_m_L * v * v / (4.0 * K), 0.4);
    const double t_exact = kHertzTimeFactor * alpha_max / v;
    EXPECT_NEAR(o.t_c_T / t_exact, 1.0, 0.01) << "v = " << v;
    EXPECT_NEAR(o.e, 1.0, 1e-3) << "v = " << v;           // elastic
    EXPECT_LT(o.peak_energy_error, 1e-3) << "v = " << v;  // symplectic: O(dt^2)
    if (t_prev > 0) EXPECT_NEAR(std::log(o.t_c_T / t_prev) / std::log(v / v_prev), -0.2, 0.005);
    t_prev = o.t_c_T;
    v_prev = v;
  }
}

TEST_P(Hertz, DampedContactTimeAndRestitutionFollowTheContactEquation) {
  const Material mat;  // gamma_n = 0.47 g/s
  for (double v : {0.3, 1.0, 3.0}) {
    const RodGeometry* g = nullptr;
    const Outcome o = collide(GetParam(), mat, v, 0.002, &g);
    const double k_n = mat.k_n_reduced(), gamma_n = mat.gamma_n_reduced();
    const double alpha_ref = std::sqrt((g->contact.m_eff_g / mat.m_L_g()) / k_n);
    const auto [t_c, e] = contact_equation(g->M_m_L, k_n, gamma_n, alpha_ref, v);
    EXPECT_NEAR(o.t_c_T / t_c, 1.0, 0.01) << "v = " << v;
    EXPECT_NEAR(o.e / e, 1.0, 0.01) << "v = " << v;
    EXPECT_LT(e, 0.95);  // the damping matters here
  }
  // Hertz's dashpot scales with sqrt(alpha): restitution falls with the impact speed.
  EXPECT_GT(collide(GetParam(), mat, 0.3, 0.002).e, collide(GetParam(), mat, 3.0, 0.002).e);
}

TEST_P(Hertz, StoredTimingIsTheCollisionAtTheReferenceSpeed) {
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 1, 1, mat, 0.02, {}, ContactModel::Hertz);
  const RodGeometry hooke = RodGeometry::from_A(7, 1, 1, mat, 0.02);
  const double m = g.contact.m_eff_g;
  const auto [t_c, e] =
      contact_equation(m, mat.k_n_dyn_cm, mat.gamma_n_g_s, g.contact.alpha_ref_cm, mat.V_cm_s());
  EXPECT_NEAR(g.contact.t_c_s / t_c, 1.0, 1e-6);
  EXPECT_NEAR(g.contact.e / e, 1.0, 1e-6);
  // At V the Hertz contact lasts about as long as the Hooke one (undamped 3.218 / pi = 1.024;
  // the damping, stronger near the peak overlap for Hertz, adds a few percent).
  EXPECT_NEAR(g.contact.t_c_s / hooke.contact.t_c_s, 1.0, 0.1);
  // dt resolves the collision at kHertzFastestImpact V: (1/4)^(1/5) shorter.
  const auto fast = contact_equation(m, mat.k_n_dyn_cm, mat.gamma_n_g_s, g.contact.alpha_ref_cm,
                                     kHertzFastestImpact * mat.V_cm_s());
  EXPECT_NEAR(g.dt_s / (0.02 * fast.first), 1.0, 1e-6);
  EXPECT_LT(g.dt_s, hooke.dt_s);
}

TEST_P(Hertz, ForcesOfOneContactAreTheLawWithItsFactorOnBothComponents) {
  // A sphere pressed alpha into a bed sphere of d (R_eff / R_ref = 1 for d = d_L), moving along
  // the tangent plane at v_t, no gravity: at that state (a new contact, no spring yet) the normal
  // force is sqrt(alpha R_eff / (alpha_ref R_ref)) k_n alpha and the tangential one the same
  // factor times -gamma_t v_t.
  const Material mat;
  for (double d : {1.0, 1.4}) {
    const RodGeometry g = RodGeometry::from_A(7, 1, 1, mat, 0.02, {}, ContactModel::Hertz);
    const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}}, d);
    const BedImageGrid grid(bed);
    DynamicsParams p = make_dynamics(g, mat, false, 0.08, 0.5, 0.5);
    p.gravity = 0;
    RodIntegrator integ(grid, g, p, GetParam());
    const double alpha = 2e-3, v_t = 0.3;
    const double reach = 0.5 * (d + g.d_S_d_L);
    RodState s;
    s.r[0] = 5;
    s.r[1] = 5;
    s.r[2] = -5 + reach - alpha;
    s.v[0] = v_t;
    integ.reset(s);
    ASSERT_EQ(integ.contacts(), 1);
    const double r_S = 0.5 * g.d_S_d_L, r_j = 0.5 * d;
    const double R_eff = r_S * r_j / (r_S + r_j), R_ref = r_S * 0.5 / (r_S + 0.5);
    const double alpha_ref = std::sqrt((g.contact.m_eff_g / mat.m_L_g()) / mat.k_n_reduced());
    const double scale = std::sqrt(alpha * R_eff / (alpha_ref * R_ref));
    EXPECT_NEAR(integ.force()[2] / (scale * mat.k_n_reduced() * alpha), 1.0, 1e-12) << d;
    const double gamma_t = TangentialSpringDashpot::kDefaultGammatRatio * mat.gamma_n_reduced();
    EXPECT_NEAR(integ.tangential_force()[0] / (-scale * gamma_t * v_t), 1.0, 1e-12) << d;
    EXPECT_NEAR(integ.elastic_energy() / (0.4 * scale * mat.k_n_reduced() * alpha * alpha), 1.0,
                1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryWidth, Hertz, ::testing::ValuesIn(rodperc::testing::lane_kernels()),
                         rodperc::testing::kernel_name);

}  // namespace
