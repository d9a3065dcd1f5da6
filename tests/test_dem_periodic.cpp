// A rod across each periodic face feels the same forces as in an explicitly tiled bed.
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.hpp"
#include "dem/percolation_run.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;
using rodperc::testing::bed_of;

namespace {

struct Tiles {
  Bed small, tiled;
};

// Random spheres (overlaps allowed: only forces are compared) in a 3 x 3 x 4 box, and the same
// bed tiled 3 x 3 x 3 (tiles stacked downwards from z = 0).
Tiles make_tiles(bool polydisperse) {
  const PeriodicBox box{3.0, 3.2, 4.0};
  RandomStream rs(4, StreamKind::Bed, 0);
  std::vector<std::array<double, 3>> c;
  std::vector<double> d;
  for (int i = 0; i < 40; ++i) {
    c.push_back({rs.uniform() * box.Lx_d_L, rs.uniform() * box.Ly_d_L, -rs.uniform() * box.Lz_d_L});
    d.push_back(polydisperse ? 0.6 + 0.8 * rs.uniform() : 1.0);
  }
  Tiles t;
  t.small = bed_of(box, c);
  t.small.d = d;
  t.tiled.box = {3 * box.Lx_d_L, 3 * box.Ly_d_L, 3 * box.Lz_d_L};
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy)
      for (int iz = 0; iz < 3; ++iz)
        for (std::size_t j = 0; j < c.size(); ++j) {
          t.tiled.x.push_back(t.small.x[j] + ix * box.Lx_d_L);
          t.tiled.y.push_back(t.small.y[j] + iy * box.Ly_d_L);
          t.tiled.z.push_back(t.small.z[j] - iz * box.Lz_d_L);
          t.tiled.d.push_back(d[j]);
        }
  return t;
}

void compare_at(const Tiles& t, const double r_small[3], const double r_tiled[3], int trial,
                int& touching) {
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 4.5, 5, mat);
  const BedImageGrid gs(t.small), gt(t.tiled);
  const DynamicsParams p = make_dynamics(g, mat, false, 0.08, 10.0);
  RodIntegrator a(gs, g, p), b(gt, g, p);
  RandomStream rs(77, StreamKind::Rod, static_cast<std::uint64_t>(trial));
  RodState s;
  rs.unit_vector(s.u[0], s.u[1], s.u[2]);
  for (int k = 0; k < 3; ++k) s.v[k] = rs.uniform() - 0.5;
  s.w[0] = s.u[1];
  s.w[1] = -s.u[0];
  s.w[2] = 0;  // perpendicular to u
  RodState sa = s, sb = s;
  for (int k = 0; k < 3; ++k) {
    sa.r[k] = r_small[k];
    sb.r[k] = r_tiled[k];
  }
  a.reset(sa);
  b.reset(sb);
  EXPECT_EQ(a.contacts(), b.contacts()) << "trial " << trial;
  touching += a.contacts() > 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.force()[k], b.force()[k], 1e-9 * (1 + std::fabs(b.force()[k])))
        << "trial " << trial;
    EXPECT_NEAR(a.torque()[k], b.torque()[k], 1e-9 * (1 + std::fabs(b.torque()[k])))
        << "trial " << trial;
  }
}

void check_all_faces(bool polydisperse) {
  const Tiles t = make_tiles(polydisperse);
  const double Lx = t.small.box.Lx_d_L, Ly = t.small.box.Ly_d_L, Lz = t.small.box.Lz_d_L;
  RandomStream rs(5, StreamKind::Rod, 999);
  int touching = 0, trial = 0;
  for (int i = 0; i < 60; ++i) {
    const double e = 0.3 * (rs.uniform() - 0.5);  // straddling the face
    const double y = rs.uniform() * Ly, x = rs.uniform() * Lx, z = -0.6 - rs.uniform() * (Lz - 1.2);
    // x faces (also many images away in the unwrapped coordinate), y faces, bottom face, top
    // face (nothing above z = 0 in either bed).
    const double cases[][6] = {
        {e, y, z, Lx + e, Ly + y, z},
        {5 * Lx + e, y, z, Lx + e, Ly + y, z},
        {x, e, z, Lx + x, Ly + e, z},
        {x, -7 * Ly + e, z, Lx + x, Ly + e, z},
        {x, y, -Lz + e, Lx + x, Ly + y, -Lz + e},
        {x, y, -6 * Lz + e, Lx + x, Ly + y, -Lz + e},
        {x, y, e - 0.2, Lx + x, Ly + y, e - 0.2},
    };
    for (const auto& c : cases) compare_at(t, c, c + 3, trial++, touching);
  }
  EXPECT_GT(touching, 40) << "the comparison must include many contacts";
}

}  // namespace

TEST(PeriodicBed, EveryFaceMatchesAnExplicitlyTiledBed) { check_all_faces(false); }
TEST(PeriodicBed, PolydisperseBedMatchesToo) { check_all_faces(true); }

TEST(PeriodicBed, NothingAboveTheTopFace) {
  // A sphere just below z = 0 has no image above: a rod resting above the top face at z = 0.55
  // touches it only from above, never an image at z = +Lz - ...
  const Bed bed = bed_of({3, 3, 3}, {{{1.5, 1.5, -0.5}}, {{1.5, 1.5, -2.6}}});
  const BedImageGrid grid(bed);
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(7, 1, 1, mat);
  RodIntegrator integ(grid, g, make_dynamics(g, mat, false, 0.08, 10));
  RodState s;
  s.r[0] = 1.5;
  s.r[1] = 1.5;
  s.r[2] = 0.3;  // would overlap the image of the lower sphere at z = +0.4
  integ.reset(s);
  EXPECT_EQ(integ.contacts(), 0);
  s.r[2] = -0.5 + 0.5 * (1 + g.d_S_d_L) - 0.001;  // on the upper sphere
  integ.reset(s);
  EXPECT_EQ(integ.contacts(), 1);
  EXPECT_GT(integ.force()[2], 0);
}
