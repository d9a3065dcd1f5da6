#pragma once
// Periodic box of the bed, in units of d_L. Convention: x in [0, Lx), y in [0, Ly),
// z in [-Lz, 0): z = 0 is the top face (docs/physics.md section 6).
#include <cmath>

namespace rodperc {

struct PeriodicBox {
  double Lx_d_L = 0, Ly_d_L = 0, Lz_d_L = 0;

  double volume() const { return Lx_d_L * Ly_d_L * Lz_d_L; }
  static double wrap(double x, double L) {
    double w = x - L * std::floor(x / L);
    return (w >= L) ? 0.0 : w;  // guard the round-off case w == L
  }
  double wrap_x(double x) const { return wrap(x, Lx_d_L); }
  double wrap_y(double y) const { return wrap(y, Ly_d_L); }
  // Into [-Lz, 0).
  double wrap_z(double z) const { return wrap(z + Lz_d_L, Lz_d_L) - Lz_d_L; }
  static double min_image(double d, double L) { return d - L * std::nearbyint(d / L); }
};

}  // namespace rodperc
