// The periodic pore network as a whole: it tiles the box, its throats respect the
// three-sphere bound, and the bottleneck path and the downward walk give the known answers on
// constructed beds.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>

#include "core/error.hpp"
#include "pores/percolation.hpp"
#include "pores/periodic_tetrahedralisation.hpp"
#include "pores/pore_geometry.hpp"
#include "pores/pore_network.hpp"
#include "pores/pore_stats.hpp"
#include "pores_fixtures.hpp"

using namespace rodperc;
using namespace rodperc::pores;
namespace fx = rodperc::pore_fixtures;

namespace {

double cells_volume(const Bed& bed, const PeriodicTetrahedralisation& t) {
  const double L[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  double v = 0;
  for (const PeriodicCell& c : t.cells) {
    double p[4][3];
    for (int k = 0; k < 4; ++k) {
      const std::size_t i = static_cast<std::size_t>(c.sphere[k]);
      const double q[3] = {bed.x[i], bed.y[i], bed.z[i]};
      for (int a = 0; a < 3; ++a) p[k][a] = q[a] + c.image[k][a] * L[a];
    }
    double u[3][3];
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) u[k][a] = p[k + 1][a] - p[0][a];
    const double det = u[0][0] * (u[1][1] * u[2][2] - u[1][2] * u[2][1]) -
                       u[0][1] * (u[1][0] * u[2][2] - u[1][2] * u[2][0]) +
                       u[0][2] * (u[1][0] * u[2][1] - u[1][1] * u[2][0]);
    v += std::abs(det) / 6;
  }
  return v;
}

// Independent check of the bottleneck: the network unrolled over z images -K..K, throats wider
// than w only; true when some pore is connected to its own image one box lower.
bool winds_in_z(const PoreNetwork& net, double w) {
  const int K = 4, layers = 2 * K + 1;
  const std::size_t n = net.pores();
  std::vector<int> comp(n * layers, -1);
  int label = 0;
  for (std::size_t s = 0; s < comp.size(); ++s) {
    if (comp[s] >= 0) continue;
    std::queue<std::size_t> q;
    q.push(s);
    comp[s] = label;
    while (!q.empty()) {
      const std::size_t st = q.front();
      q.pop();
      const std::size_t p = st % n;
      const int iz = static_cast<int>(st / n) - K;
      for (int k = 0; k < 4; ++k) {
        const Throat& t = net.throats[static_cast<std::size_t>(net.throat_of[p][k])];
        if (!(t.diameter_d_L > w)) continue;
        const bool a = net.is_side_a[p][k];
        const std::size_t np = static_cast<std::size_t>(a ? t.pore_b : t.pore_a);
        const int nz = iz + (a ? t.shift[2] : -t.shift[2]);
        if (nz < -K || nz > K) continue;
        const std::size_t ns = static_cast<std::size_t>(nz + K) * n + np;
        if (comp[ns] < 0) {
          comp[ns] = label;
          q.push(ns);
        }
      }
    }
    ++label;
  }
  for (std::size_t p = 0; p < n; ++p)
    if (comp[static_cast<std::size_t>(K) * n + p] == comp[static_cast<std::size_t>(K - 1) * n + p])
      return true;
  return false;
}

// A loose rectangular lattice (spacings 1.2, 4 sqrt(3) / 5, 1.3; every throat wide) with, when
// asked, one close-packed layer of touching spheres across the whole box at z = -4.3: every
// downward path must cross that layer's three-sphere throats.
Bed layered_bed(bool with_layer) {
  const double Lx = 6, Ly = 4 * std::sqrt(3.0), Lz = 5;
  Bed b = fx::empty_bed(Lx, Ly, Lz, with_layer ? "layer" : "lattice");
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 3; ++k)
        fx::add_sphere(b, 1.2 * i + 0.3, Ly / 5 * j + 0.2, -0.5 - 1.3 * k);
  if (with_layer)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 8; ++j)
        fx::add_sphere(b, i + 0.5 * (j % 2) + 0.05, j * std::sqrt(3.0) / 2 + 0.1, -4.3);
  return b;
}

}  // namespace

TEST(PoresNetwork, RandomBedsTileTheBoxAndRespectTheThreeSphereBound) {
  for (std::uint64_t seed : {1, 2}) {
    const Bed bed = fx::random_bed(200, 7.0, seed);
    ASSERT_EQ(bed.size(), 200u);
    const PeriodicTetrahedralisation t = tetrahedralise_periodic(bed);
    EXPECT_NEAR(cells_volume(bed, t), bed.box.volume(), 1e-9 * bed.box.volume());
    const PoreNetwork net = build_pore_network(bed);
    EXPECT_EQ(net.throats.size(), 2 * net.pores());  // every cell has 4 facets, each shared
    const PoreSummary s = summarise(net);
    EXPECT_EQ(s.narrow_throats, 0u);
    EXPECT_GE(s.throats.min_d_L, kThreeSphereThroat_d_L - 1e-9);
    // Equal spheres: a pore's sphere is at least as large as each of its throats.
    for (const Throat& th : net.throats) {
      EXPECT_GE(net.pore_diameter_d_L[static_cast<std::size_t>(th.pore_a)], th.diameter_d_L - 1e-9);
      EXPECT_GE(net.pore_diameter_d_L[static_cast<std::size_t>(th.pore_b)], th.diameter_d_L - 1e-9);
    }
    // Delaunay: every pore's tangent sphere is clear of the spheres across its faces.
    EXPECT_EQ(net.pores_not_empty, 0u);
    // Every pore has a downward facet.
    for (const auto& f : net.facet_down) EXPECT_TRUE(f[0] || f[1] || f[2] || f[3]);
  }
}

TEST(PoresNetwork, PolydisperseRandomBedTilesTheBox) {
  const Bed bed = fx::random_bed(200, 7.0, 3, 1.0, 1.6, 0.3);
  const PeriodicTetrahedralisation t = tetrahedralise_periodic(bed);
  EXPECT_EQ(t.hidden_spheres, 0);
  EXPECT_NEAR(cells_volume(bed, t), bed.box.volume(), 1e-9 * bed.box.volume());
  const PoreNetwork net = build_pore_network(bed);
  EXPECT_TRUE(net.polydisperse);
  for (const Throat& th : net.throats) EXPECT_GT(th.diameter_d_L, 0);
  // The power construction is not the additively weighted one: a few pores' tangent spheres
  // overlap a neighbour (the measured size of the approximation, reported by rodperc pores).
  EXPECT_LT(net.pores_not_empty, net.pores() / 5) << net.pores_not_empty << " of " << net.pores();
}

TEST(PoresPercolation, BottleneckAgreesWithTheUnrolledNetwork) {
  const Bed bed = fx::random_bed(200, 7.0, 4);
  const PoreNetwork net = build_pore_network(bed);
  const Bottleneck b = bottleneck_threshold(net);
  ASSERT_TRUE(b.percolates);
  EXPECT_TRUE(winds_in_z(net, b.d_max_d_L * (1 - 1e-9)));
  EXPECT_FALSE(winds_in_z(net, b.d_max_d_L * (1 + 1e-9)));
  EXPECT_NEAR(b.R_perc, 1 / b.d_max_d_L, 1e-12);
}

TEST(PoresPercolation, LatticesHaveTheirKnownThresholds) {
  // Simple cubic: the square faces, sqrt(2) - 1.
  const Bottleneck sc = bottleneck_threshold(build_pore_network(fx::simple_cubic(4)));
  EXPECT_NEAR(sc.d_max_d_L, std::sqrt(2.0) - 1, 1e-9);
  // FCC: every path leaves an octahedron through a triangle of touching spheres: R_t.
  const Bottleneck f = bottleneck_threshold(build_pore_network(fx::fcc(3)));
  EXPECT_NEAR(f.R_perc, kR_t, 1e-6);
}

TEST(PoresPercolation, AClosePackedLayerSetsTheThresholdBetween63And66) {
  const Bottleneck open = bottleneck_threshold(build_pore_network(layered_bed(false)));
  EXPECT_LT(open.R_perc, 2.0);
  const Bottleneck layer = bottleneck_threshold(build_pore_network(layered_bed(true)));
  EXPECT_GT(layer.R_perc, 6.3);
  EXPECT_LT(layer.R_perc, 6.6);
  EXPECT_NEAR(layer.R_perc, kR_t, 1e-6);
}

TEST(PoresTrapping, WalkersStopAboveTheLayerOrPassIt) {
  const PoreNetwork net = build_pore_network(fx::fcc(3));
  // R = 6.3 spheres pass no three-sphere triangle: they stop inside the octahedron or
  // tetrahedron they start in, within a hole's height of the top face.
  const TrapDepthPrediction big = predict_trap_depths(net, 6.3, 500, 1, 30.0);
  EXPECT_EQ(big.stopped, 500);
  for (double d : big.stop_depths_d_L) EXPECT_LT(d, 1.5);
  // R = 6.6 spheres pass every throat, and every pore has a downward facet: none stops.
  const TrapDepthPrediction small = predict_trap_depths(net, 6.6, 500, 1, 30.0);
  EXPECT_EQ(small.stopped, 0);
  EXPECT_TRUE(std::isinf(small.lambda_ml_d_L));
  // In the layered bed, R = 6.3 spheres stop at the layer (z = -4.3), not before, if they
  // start above it.
  const PoreNetwork layered = build_pore_network(layered_bed(true));
  const TrapDepthPrediction at_layer = predict_trap_depths(layered, 6.3, 500, 2, 30.0);
  EXPECT_EQ(at_layer.stopped, 500);
  for (double d : at_layer.stop_depths_d_L) {
    EXPECT_GT(d, 2.5);
    EXPECT_LT(d, 4.3);
  }
}

TEST(PoresTrapping, RefusesBadInput) {
  const PoreNetwork net = build_pore_network(fx::fcc(3));
  EXPECT_THROW(predict_trap_depths(net, 1.0, 10, 1, 10), InputError);
  EXPECT_THROW(predict_trap_depths(net, 6, 0, 1, 10), InputError);
  EXPECT_THROW(predict_trap_depths(net, 6, 10, 1, 0), InputError);
}
