#pragma once
// Constructed beds for the pore-network tests: lattices with known throats and pores.
#include <cmath>
#include <random>
#include <string>

#include "bed/bed.hpp"

namespace rodperc::pore_fixtures {

inline void add_sphere(Bed& b, double x, double y, double z, double d = 1.0) {
  b.x.push_back(b.box.wrap_x(x));
  b.y.push_back(b.box.wrap_y(y));
  b.z.push_back(b.box.wrap_z(z));
  b.d.push_back(d);
}

inline Bed empty_bed(double Lx, double Ly, double Lz, const std::string& id) {
  Bed b;
  b.box = {Lx, Ly, Lz};
  b.id = id;
  b.origin = "test";
  return b;
}

// Simple cubic lattice of touching unit spheres, cells^3 spheres (spacing 1).
inline Bed simple_cubic(int cells) {
  Bed b = empty_bed(cells, cells, cells, "sc");
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k) add_sphere(b, i + 0.25, j + 0.25, -k - 0.25);
  return b;
}

// FCC of touching unit spheres: conventional cube a = sqrt(2), 4 spheres per cube.
inline Bed fcc(int cells) {
  const double a = std::sqrt(2.0), L = cells * a;
  Bed b = empty_bed(L, L, L, "fcc");
  const double basis[4][3] = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& s : basis)
          add_sphere(b, (i + s[0]) * a + 0.1, (j + s[1]) * a + 0.1, -(k + s[2]) * a - 0.1);
  return b;
}

// Random sequential addition of non-overlapping spheres (diameters d_small or d_large, the
// fraction of large ones given) in an L^3 box: a loose random bed without overlaps.
inline Bed random_bed(int n, double L, std::uint64_t seed, double d_small = 1.0,
                      double d_large = 1.0, double large_fraction = 0.0) {
  Bed b = empty_bed(L, L, L, "rsa");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int tries = 0;
  while (static_cast<int>(b.size()) < n && tries < 2000000) {
    ++tries;
    const double d = (u(rng) < large_fraction) ? d_large : d_small;
    const double x = u(rng) * L, y = u(rng) * L, z = -u(rng) * L;
    bool ok = true;
    for (std::size_t i = 0; i < b.size() && ok; ++i) {
      const double dx = PeriodicBox::min_image(x - b.x[i], L),
                   dy = PeriodicBox::min_image(y - b.y[i], L),
                   dz = PeriodicBox::min_image(z - b.z[i], L);
      const double c = 0.5 * (d + b.d[i]);
      ok = dx * dx + dy * dy + dz * dz >= c * c;
    }
    if (ok) add_sphere(b, x, y, z, d);
  }
  return b;
}

}  // namespace rodperc::pore_fixtures
