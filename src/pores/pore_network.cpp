#include "pores/pore_network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "pores/pore_geometry.hpp"

namespace rodperc::pores {

namespace {
// Calibration of estimate_pores_cost: rodperc pores (default walks, 21 R values x 2000
// walkers) on jittered FCC beds of 2916, 32000, 108000 and 296352 spheres on the shared 2-core
// development machine: 1.2, 5.7, 12.9 and 40.9 s; peak RSS 24, 97, 319 and 819 MB
// (docs/PORES.md, "Time and memory").
constexpr double kPoresSecondsPerSphere = 1.35e-4;
constexpr double kPoresSecondsPerWalk = 2e-5;
constexpr double kPoresBaseMB = 20;
constexpr double kPoresMBPerSphere = 2.8e-3;
}  // namespace

void check_tetrahedralisable(const Bed& bed) {
  const std::size_t n = bed.size();
  if (n < 4)
    throw InputError("pores: bed " + bed.id + " has " + std::to_string(n) +
                     " spheres: a pore network needs at least 4");
  const double l_max = std::max({bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L});
  const double eps = 1e-6 * l_max;
  using V = std::array<double, 3>;
  auto at = [&](std::size_t i) { return V{bed.x[i], bed.y[i], bed.z[i]}; };
  auto sub = [](const V& a, const V& b) { return V{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto cross = [](const V& a, const V& b) {
    return V{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  // The farthest centre from the first, the farthest from their line, the farthest from their
  // plane: each spread below eps is a degenerate dimension.
  const V p0 = at(0);
  std::size_t i1 = 0;
  double best = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (const double d2 = dot(sub(at(i), p0), sub(at(i), p0)); d2 > best) best = d2, i1 = i;
  const V u = sub(at(i1), p0);
  const double lu = std::sqrt(dot(u, u));
  std::size_t i2 = 0;
  best = 0;
  if (lu > eps)
    for (std::size_t i = 0; i < n; ++i) {
      const V c = cross(sub(at(i), p0), u);
      if (const double d = std::sqrt(dot(c, c)) / lu; d > best) best = d, i2 = i;
    }
  if (!(best > eps)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "(within %.3g d_L)", eps);
    throw InputError("pores: bed " + bed.id + ": its " + std::to_string(n) +
                     " sphere centres lie on one line " + buf +
                     ": a pore network needs centres that span 3 dimensions");
  }
  const V nrm = cross(u, sub(at(i2), p0));
  const double ln = std::sqrt(dot(nrm, nrm));
  double thick = 0;
  for (std::size_t i = 0; i < n; ++i)
    thick = std::max(thick, std::abs(dot(sub(at(i), p0), nrm)) / ln);
  if (!(thick > eps)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "(within %.3g d_L)", eps);
    throw InputError("pores: bed " + bed.id + ": its " + std::to_string(n) +
                     " sphere centres lie in one plane " + buf +
                     ": a pore network needs centres that span 3 dimensions");
  }
}

PoresCost estimate_pores_cost(std::size_t spheres, double walks) {
  // Linear in the spheres (the tetrahedralisation and its about 6.5 cells per sphere dominate),
  // plus the walks, about 20 us per walker.
  PoresCost c;
  const double n = static_cast<double>(spheres);
  c.seconds = kPoresSecondsPerSphere * n + kPoresSecondsPerWalk * walks;
  c.megabytes = kPoresBaseMB + kPoresMBPerSphere * n;
  return c;
}

PoreNetwork build_pore_network(const Bed& bed, const Progress& progress) {
  check_tetrahedralisable(bed);
  const PeriodicTetrahedralisation tet = tetrahedralise_periodic(bed, progress);
  PoreNetwork net;
  net.box = bed.box;
  net.hidden_spheres = tet.hidden_spheres;
  net.margin_d_L = tet.margin_d_L;
  const auto [dmin, dmax] = std::minmax_element(bed.d.begin(), bed.d.end());
  net.polydisperse = (*dmax - *dmin) > 1e-12 * *dmax;

  const double L[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  auto ball = [&](int sphere, const Image& im, const Image& extra) {
    const std::size_t i = static_cast<std::size_t>(sphere);
    return Ball{bed.x[i] + (im[0] + extra[0]) * L[0], bed.y[i] + (im[1] + extra[1]) * L[1],
                bed.z[i] + (im[2] + extra[2]) * L[2], 0.5 * bed.d[i]};
  };
  const std::size_t n = tet.cells.size();
  net.pore_diameter_d_L.resize(n);
  net.pore_centroid_z_d_L.resize(n);
  net.pore_top_z_d_L.resize(n);
  net.pore_bottom_z_d_L.resize(n);
  net.throat_of.assign(n, {-1, -1, -1, -1});
  net.is_side_a.assign(n, {0, 0, 0, 0});
  net.facet_down.assign(n, {0, 0, 0, 0});
  std::vector<Ball> tangent(n);
  std::vector<char> no_tangent(n, 0);
  for (std::size_t c = 0; c < n; ++c) {
    if (progress && ((c + 1) & 0xffff) == 0) progress("pore sizes", double(c + 1) / double(n));
    const PeriodicCell& cell = tet.cells[c];
    Ball b[4];
    for (int k = 0; k < 4; ++k) b[k] = ball(cell.sphere[k], cell.image[k], {0, 0, 0});
    tangent[c] = tangent_sphere(b[0], b[1], b[2], b[3]);
    if (!std::isfinite(tangent[c].r)) {
      // No sphere touches all four (possible for a power cell of unequal spheres): the largest
      // sphere at the orthogonal centre that touches none of them stands in, and the pore
      // counts as not empty below.
      const OrthoSphere o = ortho_sphere(b[0], b[1], b[2], b[3]);
      double r = std::numeric_limits<double>::infinity();
      for (const Ball& v : b)
        r = std::min(r, std::sqrt((o.x - v.x) * (o.x - v.x) + (o.y - v.y) * (o.y - v.y) +
                                  (o.z - v.z) * (o.z - v.z)) -
                            v.r);
      tangent[c] = Ball{o.x, o.y, o.z, o.ok ? r : 0.0};
      ++net.pores_not_empty;
      no_tangent[c] = 1;
    }
    net.pore_diameter_d_L[c] = 2 * tangent[c].r;
    net.pore_centroid_z_d_L[c] = 0.25 * (b[0].z + b[1].z + b[2].z + b[3].z);
    net.pore_top_z_d_L[c] = std::max({b[0].z, b[1].z, b[2].z, b[3].z});
    net.pore_bottom_z_d_L[c] = std::min({b[0].z, b[1].z, b[2].z, b[3].z});
    for (int k = 0; k < 4; ++k) {
      const Ball& p0 = b[(k + 1) % 4];
      const Ball& p1 = b[(k + 2) % 4];
      const Ball& p2 = b[(k + 3) % 4];
      const double ux = p1.x - p0.x, uy = p1.y - p0.y, uz = p1.z - p0.z;
      const double vx = p2.x - p0.x, vy = p2.y - p0.y, vz = p2.z - p0.z;
      const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      // Outward: away from the opposite vertex.
      const double side = nx * (b[k].x - p0.x) + ny * (b[k].y - p0.y) + nz * (b[k].z - p0.z);
      const double out_z = side > 0 ? -nz : nz;
      net.facet_down[c][k] =
          out_z < -1e-12 * (ux * ux + uy * uy + uz * uz + vx * vx + vy * vy + vz * vz);
    }
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (progress && ((c + 1) & 0xffff) == 0) progress("throat sizes", double(c + 1) / double(n));
    const PeriodicCell& cell = tet.cells[c];
    for (int k = 0; k < 4; ++k) {
      const std::size_t o = static_cast<std::size_t>(cell.neighbour[k]);
      const int j = cell.neighbour_facet[k];
      // Each facet once: from the pore with the smaller (index, facet).
      if (o < c || (o == c && j < k)) continue;
      Ball f[3];
      int m = 0;
      for (int v = 0; v < 4; ++v)
        if (v != k) f[m++] = ball(cell.sphere[v], cell.image[v], {0, 0, 0});
      Throat t;
      t.pore_a = static_cast<int>(c);
      t.pore_b = static_cast<int>(o);
      t.shift = cell.neighbour_shift[k];
      t.diameter_d_L = throat_diameter_d_L(f[0], f[1], f[2]);
      const int id = static_cast<int>(net.throats.size());
      net.throats.push_back(t);
      net.throat_of[c][k] = id;
      net.is_side_a[c][k] = 1;
      net.throat_of[o][j] = id;
      net.is_side_a[o][j] = (o == c && j == k) ? 1 : 0;
    }
  }
  // Local emptiness of every pore's tangent sphere against the sphere across each face.
  for (std::size_t c = 0; c < n; ++c) {
    const PeriodicCell& cell = tet.cells[c];
    if (no_tangent[c]) continue;  // counted already
    const Ball& t = tangent[c];
    bool clear = true;
    for (int k = 0; k < 4 && clear; ++k) {
      const PeriodicCell& o = tet.cells[static_cast<std::size_t>(cell.neighbour[k])];
      const int j = cell.neighbour_facet[k];
      const Ball q = ball(o.sphere[j], o.image[j], cell.neighbour_shift[k]);
      const double dx = q.x - t.x, dy = q.y - t.y, dz = q.z - t.z;
      clear = std::sqrt(dx * dx + dy * dy + dz * dz) >= q.r + t.r - 1e-9;
    }
    if (!clear) ++net.pores_not_empty;
  }
  return net;
}

}  // namespace rodperc::pores
