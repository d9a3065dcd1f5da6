// Exact pore and throat sizes: single configurations with closed-form answers, and
// periodic lattices whose every pore and throat is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "pores/periodic_tetrahedralisation.hpp"
#include "pores/pore_geometry.hpp"
#include "pores/pore_network.hpp"
#include "pores/pore_stats.hpp"
#include "pores_fixtures.hpp"

using namespace rodperc;
using namespace rodperc::pores;

namespace {

// Four touching unit spheres on a regular tetrahedron of edge 1.
struct RegularTet {
  Ball v[4];
  RegularTet() {
    const double s =
        1.0 / std::sqrt(8.0);  // vertices (+-1, +-1, +-1) with even sign, edge sqrt(8) s
    v[0] = {s, s, s, 0.5};
    v[1] = {s, -s, -s, 0.5};
    v[2] = {-s, s, -s, 0.5};
    v[3] = {-s, -s, s, 0.5};
  }
};

}  // namespace

TEST(PoresGeometry, ThreeTouchingSpheresGiveTheRtThroat) {
  const RegularTet t;
  const double throat = throat_diameter_d_L(t.v[0], t.v[1], t.v[2]);
  EXPECT_NEAR(throat, 2.0 / std::sqrt(3.0) - 1.0, 1e-12);
  EXPECT_NEAR(1.0 / throat, 6.464, 5e-4);
  EXPECT_NEAR(kR_t, 6.4641016, 1e-6);
}

TEST(PoresGeometry, RegularTetrahedronPoreIsTheCircumsphereGap) {
  const RegularTet t;
  // Circumradius of a regular tetrahedron of edge a is a sqrt(6) / 4.
  EXPECT_NEAR(pore_diameter_d_L(t.v[0], t.v[1], t.v[2], t.v[3]), 2 * std::sqrt(6.0) / 4 - 1, 1e-12);
}

TEST(PoresGeometry, PolydisperseThroatMatchesDescartes) {
  // Two touching spheres of radius 1/2 and a sphere of radius 1 touching both: the inner Soddy
  // circle has curvature k4 = k1 + k2 + k3 + 2 sqrt(k1 k2 + k2 k3 + k3 k1) = 5 + 2 sqrt(8).
  const Ball a{-0.5, 0, 0, 0.5}, b{0.5, 0, 0, 0.5}, c{0, std::sqrt(2.0), 0, 1.0};
  const double r4 = 1.0 / (5 + 2 * std::sqrt(8.0));
  EXPECT_NEAR(throat_diameter_d_L(a, b, c), 2 * r4, 1e-12);
  // Any order of the three, and the plane tilted in space.
  EXPECT_NEAR(throat_diameter_d_L(c, a, b), 2 * r4, 1e-12);
  const double cs = std::cos(0.7), sn = std::sin(0.7);
  auto tilt = [&](Ball p) {
    return Ball{p.x, cs * p.y - sn * p.z + 3, sn * p.y + cs * p.z - 2, p.r};
  };
  EXPECT_NEAR(throat_diameter_d_L(tilt(b), tilt(c), tilt(a)), 2 * r4, 1e-12);
}

TEST(PoresGeometry, GrowingEverySphereShrinksTheGapByTheSameAmount) {
  // The sphere tangent to spheres of radii r_i + e has radius r - e: exact for any radii.
  const Ball a{0.1, 0.0, 0.0, 0.5}, b{1.3, 0.2, 0.0, 0.7}, c{0.6, 1.2, 0.1, 0.4},
      d{0.7, 0.5, 1.1, 0.6};
  const double e = 0.05;
  auto grow = [&](Ball p) {
    p.r += e;
    return p;
  };
  EXPECT_NEAR(pore_diameter_d_L(grow(a), grow(b), grow(c), grow(d)),
              pore_diameter_d_L(a, b, c, d) - 2 * e, 1e-12);
  EXPECT_NEAR(throat_diameter_d_L(grow(a), grow(b), grow(c)), throat_diameter_d_L(a, b, c) - 2 * e,
              1e-12);
}

TEST(PoresGeometry, OverlapsCloseTheThroat) {
  // Three spheres closer than touching: the in-plane gap is negative.
  const double s = 0.8 / std::sqrt(3.0);  // circumradius of an equilateral triangle of side 0.8
  const Ball a{s, 0, 0, 0.5}, b{-0.5 * s, 0.4, 0, 0.5}, c{-0.5 * s, -0.4, 0, 0.5};
  EXPECT_NEAR(throat_diameter_d_L(a, b, c), 2 * (s - 0.5), 1e-12);
  EXPECT_LT(throat_diameter_d_L(a, b, c), 0);
}

TEST(PoresLattice, SimpleCubicThroatsAndPores) {
  const Bed bed = pore_fixtures::simple_cubic(4);
  const PoreNetwork net = build_pore_network(bed);
  // Every cell is a piece of a unit cube: its circumsphere is the cube's, sqrt(3)/2.
  for (double p : net.pore_diameter_d_L) EXPECT_NEAR(p, std::sqrt(3.0) - 1, 1e-9);
  // Throats on the cube faces (half squares) are sqrt(2) - 1; those inside a cube are wider.
  const PoreSummary s = summarise(net);
  EXPECT_NEAR(s.throats.min_d_L, std::sqrt(2.0) - 1, 1e-9);
  std::size_t face_throats = 0;
  for (const Throat& t : net.throats)
    if (std::abs(t.diameter_d_L - (std::sqrt(2.0) - 1)) < 1e-9) ++face_throats;
  // 3 square faces per sphere, each split into 2 triangles.
  EXPECT_EQ(face_throats, 6 * bed.size());
  EXPECT_EQ(s.narrow_throats, 0u);
}

TEST(PoresLattice, FccThroatsArePackedTrianglesAndOctahedra) {
  const Bed bed = pore_fixtures::fcc(3);
  const PoreNetwork net = build_pore_network(bed);
  // 2 tetrahedral and 1 octahedral hole per sphere; an octahedron is cut into 4 cells.
  EXPECT_EQ(net.pores(), 6 * bed.size());
  std::map<long, int> pores, throats;
  for (double p : net.pore_diameter_d_L) ++pores[std::lround(p * 1e6)];
  for (const Throat& t : net.throats) ++throats[std::lround(t.diameter_d_L * 1e6)];
  const long tet = std::lround((std::sqrt(6.0) / 2 - 1) * 1e6),
             oct = std::lround((std::sqrt(2.0) - 1) * 1e6);
  const long tri = std::lround((2 / std::sqrt(3.0) - 1) * 1e6);
  ASSERT_EQ(pores.size(), 2u);
  EXPECT_EQ(pores[tet], static_cast<int>(2 * bed.size()));
  EXPECT_EQ(pores[oct], static_cast<int>(4 * bed.size()));
  ASSERT_EQ(throats.size(), 2u);
  // 8 triangles of touching spheres per octahedron, 4 per tetrahedron, each shared by 2 holes.
  EXPECT_EQ(throats[tri], static_cast<int>(8 * bed.size()));
  // 4 inner faces per octahedron split into 4 (around the chosen diagonal).
  EXPECT_EQ(throats[oct], static_cast<int>(4 * bed.size()));
  const PoreSummary s = summarise(net);
  EXPECT_EQ(s.narrow_throats, 0u);
  // As size ratios: the packed triangles are R_t = 6.464 (bin 54 of 1 + 0.1 k), the octahedra's
  // inner faces 1 / (sqrt(2) - 1) = 2.414 (bin 14).
  EXPECT_EQ(s.throats.ratio_hist[54], static_cast<long>(8 * bed.size()));
  EXPECT_EQ(s.throats.ratio_hist[14], static_cast<long>(4 * bed.size()));
  EXPECT_NEAR(s.throats.mean_size_ratio, (8 * kR_t + 4 / (std::sqrt(2.0) - 1)) / 12, 1e-6);
  EXPECT_NEAR(s.mean_pore_size_ratio,
              1.0 / ((2 * (std::sqrt(6.0) / 2 - 1) + 4 * (std::sqrt(2.0) - 1)) / 6), 1e-6);
}

TEST(PoresLattice, PolydisperseLatticeThroatIsTheHandComputedOne) {
  // Simple cubic lattice of unit spheres (spacing 1) with a smaller sphere at every body
  // centre (CsCl-like), 0.02 d_L short of touching the corners. The tightest throats are the
  // triangles of two touching corners and a body centre, whose gap is computed by hand below.
  const double rs = std::sqrt(3.0) / 2 - 0.5 - 0.02;
  Bed bed = pore_fixtures::empty_bed(3, 3, 3, "cscl");
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        pore_fixtures::add_sphere(bed, i + 0.1, j + 0.1, -k - 0.1);
        pore_fixtures::add_sphere(bed, i + 0.6, j + 0.6, -k - 0.6, 2 * rs);
      }
  const PoreNetwork net = build_pore_network(bed);
  EXPECT_TRUE(net.polydisperse);
  EXPECT_EQ(net.hidden_spheres, 0);
  // Hand computation of the throat of corners A = (0,0,0), B = (1,0,0) (radius 1/2, touching)
  // and the centre C = (1/2, 1/2, 1/2) (radius rs): in the plane, C is at height h = 1/sqrt(2)
  // above the midpoint of AB; the gap circle is centred on that axis at height y with
  // sqrt(1/4 + y^2) = 1/2 + r and h - y = rs + r, so r = ((h - rs)^2) / (1 + 2 (h - rs)).
  const double h = 1 / std::sqrt(2.0), r_hand = (h - rs) * (h - rs) / (1 + 2 * (h - rs));
  bool found = false;
  for (const Throat& t : net.throats) found = found || std::abs(t.diameter_d_L - 2 * r_hand) < 1e-9;
  EXPECT_TRUE(found) << "no throat of size " << 2 * r_hand;
  // No throat is narrower than the hand value: the corner-corner-centre faces are the tightest.
  const PoreSummary s = summarise(net);
  EXPECT_NEAR(s.throats.min_d_L, 2 * r_hand, 1e-9);
}
