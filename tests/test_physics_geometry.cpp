// Rod geometry (docs/physics.md section 2) and contact timing (section 1).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "geometry/rod_geometry.hpp"

using namespace rodperc;

TEST(RodGeometry, LengthIdentityForSeveralCases) {
  const Material mat;
  struct C {
    double R, A;
    int n;
  } cases[] = {{7, 3.01, 5}, {7, 7, 11}, {5, 1.5, 5}, {10, 10, 11},
               {6.46, 5, 5}, {8, 2, 2},  {9, 4.2, 5}};
  for (const C& c : cases) {
    const RodGeometry g = RodGeometry::from_A(c.R, c.A, c.n, mat);
    const double d_S = 1.0 / c.R;
    EXPECT_NEAR(g.d_S_d_L, d_S, 1e-15);
    EXPECT_NEAR(g.delta_d_L, d_S * (c.n - c.A) / (c.n - 1), 1e-15);
    EXPECT_NEAR((c.n - 1) * (g.d_S_d_L - g.delta_d_L) + g.d_S_d_L, g.l_d_L, 1e-14);
    EXPECT_NEAR(g.l_d_L, c.A / c.R, 1e-15);
    EXPECT_NEAR(g.Lstar, c.A / c.R, 1e-15);
    ASSERT_EQ(static_cast<int>(g.offsets_d_L.size()), c.n);
    double sum = 0;
    for (double s : g.offsets_d_L) sum += s;
    EXPECT_NEAR(sum, 0.0, 1e-15);  // centred on the centre of mass
    EXPECT_NEAR(g.offsets_d_L.back() - g.offsets_d_L.front() + d_S, g.l_d_L, 1e-14);
    EXPECT_GE(g.delta_d_L, 0.0);
    EXPECT_LT(g.delta_d_L, d_S);
  }
}

TEST(RodGeometry, CylinderInertiaAtR7A5) {
  const RodGeometry g = RodGeometry::from_A(7, 5, 5, Material{});
  EXPECT_NEAR(g.M_g, 9.16e-5, 0.005e-5);
  EXPECT_NEAR(g.I_perp_g_cm2, 1.60e-7, 0.005e-7);
  EXPECT_NEAR(g.delta_d_L, 0.0, 1e-15);  // A = n: touching constituents
}

TEST(RodGeometry, ContactTimingAndRestitutionOfThePaper) {
  const Material mat;
  const RodGeometry g7 = RodGeometry::from_A(7, 1, 1, mat);
  EXPECT_NEAR(g7.contact.t_c_s, 3.548e-5, 0.001e-5);
  EXPECT_NEAR(g7.contact.e, 0.504, 0.0005);
  EXPECT_NEAR(g7.dt_s, 7.10e-7, 0.005e-7);
  EXPECT_NEAR(1.0 / g7.dt_T, 20100, 100);
  const RodGeometry g10 = RodGeometry::from_A(10, 1, 1, mat);
  EXPECT_NEAR(g10.dt_s, 4.36e-7, 0.005e-7);
  const RodGeometry g5 = RodGeometry::from_A(5, 1, 1, mat);
  EXPECT_NEAR(g5.contact.e, 0.665, 0.001);  // the paper's "e <= 0.6" fails here
}

TEST(RodGeometry, AutoConstituentRule) {
  EXPECT_EQ(auto_constituents(1.0), 1);
  EXPECT_EQ(auto_constituents(1.5), 5);
  EXPECT_EQ(auto_constituents(4.99), 5);
  EXPECT_EQ(auto_constituents(5.0), 11);
  EXPECT_EQ(auto_constituents(10), 11);
  EXPECT_EQ(RodGeometry::from_Lstar(7, 1.0, kAutoN, Material{}).n, 11);
  EXPECT_EQ(RodGeometry::from_Lstar(7, 0.43, kAutoN, Material{}).n, 5);
  EXPECT_EQ(RodGeometry::from_Lstar(7, 1.0 / 7.0, kAutoN, Material{}).n, 1);
}

TEST(RodGeometry, SphereIsANOneRod) {
  const RodGeometry g = RodGeometry::from_A(7, 1, 1, Material{});
  EXPECT_TRUE(g.is_sphere());
  const double d_S = 0.2 / 7;
  EXPECT_NEAR(g.M_g, std::numbers::pi * d_S * d_S * d_S / 6, 1e-18);
  EXPECT_EQ(g.offsets_d_L[0], 0.0);
}

void expect_refused(double R, double A, int n, const char* needle) {
  try {
    RodGeometry::from_A(R, A, n, Material{});
    ADD_FAILURE() << "accepted R=" << R << " A=" << A << " n=" << n;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(RodGeometry, InvalidCombinationsAreRefusedWithTheRange) {
  expect_refused(7, 6, 5, "1 < A <= n");      // A > n
  expect_refused(7, 0.5, 5, "A must be");     // A < 1
  expect_refused(7, 2, 1, "requires A = 1");  // sphere with A != 1
  expect_refused(1.0, 2, 5, "R must be");     // R <= 1
  expect_refused(0.5, 2, 5, "R must be");
  expect_refused(7, 2, 65, "n must be in [1, 64]");
  expect_refused(NAN, 2, 5, "R must be");
  expect_refused(7, INFINITY, 5, "A must be");
  expect_refused(7, 1.0, 5, "1 < A <= n");  // A = 1 needs n = 1
  EXPECT_THROW(RodGeometry::from_Lstar(7, -1, 5, Material{}), InputError);
}

TEST(RodGeometry, OverdampedContactIsRefused) {
  Material m;
  m.gamma_n_g_s = 100.0;
  EXPECT_THROW(RodGeometry::from_A(7, 3, 5, m), InputError);
}
