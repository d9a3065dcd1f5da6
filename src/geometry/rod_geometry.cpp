#include "geometry/rod_geometry.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.hpp"

namespace rodperc {

namespace {
constexpr double kATolerance = 1e-9;  // A = 1 and A = n are compared with this slack

std::string describe(double R, double A, int n) {
  std::ostringstream os;
  os << "(R = " << R << ", A = " << A << ", L* = " << A / R << ", n = " << n << ")";
  return os.str();
}
}  // namespace

int auto_constituents(double A) {
  if (std::fabs(A - 1.0) <= kATolerance) return 1;
  if (A < 5.0) return 5;
  return 11;
}

RodGeometry RodGeometry::from_Lstar(double R, double Lstar, int n, const Material& mat,
                                    double dt_fraction, MassModel mass, ContactModel contact) {
  if (!std::isfinite(Lstar) || !(Lstar > 0.0)) {
    std::ostringstream os;
    os << "L* = " << Lstar << " is invalid: L* must be finite and > 0 (L* >= 1/R)";
    throw InputError(os.str());
  }
  return from_A(R, Lstar * R, n, mat, dt_fraction, mass, contact);
}

RodGeometry RodGeometry::from_A(double R, double A, int n, const Material& mat, double dt_fraction,
                                MassModel mass, ContactModel contact) {
  if (!std::isfinite(R) || !(R > 1.0)) {
    std::ostringstream os;
    os << "size ratio R = " << R << " is invalid: R must be finite and > 1";
    throw InputError(os.str());
  }
  if (!std::isfinite(A) || A < 1.0 - kATolerance) {
    std::ostringstream os;
    os << "aspect ratio A = " << A << " " << describe(R, A, n)
       << " is invalid: A must be finite and >= 1 (L* >= 1/R = " << 1.0 / R << ")";
    throw InputError(os.str());
  }
  if (n == kAutoN) n = auto_constituents(A);
  if (n < 1 || n > kMaxConstituents) {
    std::ostringstream os;
    os << "n = " << n << " " << describe(R, A, n) << " is invalid: n must be in [1, "
       << kMaxConstituents << "] or auto";
    throw InputError(os.str());
  }
  if (n == 1 && std::fabs(A - 1.0) > kATolerance) {
    std::ostringstream os;
    os << "n = 1 " << describe(R, A, n) << " is a sphere and requires A = 1 (L* = 1/R = " << 1.0 / R
       << ")";
    throw InputError(os.str());
  }
  if (n >= 2 && !(A > 1.0 + kATolerance && A <= n + kATolerance)) {
    std::ostringstream os;
    os << "A = " << A << " " << describe(R, A, n) << " is invalid for n = " << n
       << ": need 1 < A <= n (L* in (" << 1.0 / R << ", " << n / R << "])";
    throw InputError(os.str());
  }
  if (!std::isfinite(dt_fraction) || !(dt_fraction > 0.0) || dt_fraction > 100.0) {
    std::ostringstream os;
    os << "dt_fraction = " << dt_fraction
       << " is invalid: need 0 < dt_fraction <= 100 (t_c/50 = 0.02 is the default)";
    throw InputError(os.str());
  }
  if (n >= 2) A = std::fmin(A, static_cast<double>(n));

  RodGeometry g;
  g.size_ratio = R;
  g.A = (n == 1) ? 1.0 : A;
  g.n = n;
  g.Lstar = g.A / R;
  g.d_S_d_L = 1.0 / R;
  g.l_d_L = g.A * g.d_S_d_L;
  g.delta_d_L = (n == 1) ? 0.0 : g.d_S_d_L * (n - g.A) / (n - 1);
  const double pitch = g.d_S_d_L - g.delta_d_L;
  g.offsets_d_L.resize(n);
  for (int k = 0; k < n; ++k) g.offsets_d_L[k] = (k - 0.5 * (n - 1)) * pitch;
  g.half_axis_d_L = 0.5 * (n - 1) * pitch;

  const double d_S_cm = mat.d_L_cm / R;
  const double l_cm = g.l_d_L * mat.d_L_cm;
  const double m_S = mat.rho_g_cm3 * std::numbers::pi * d_S_cm * d_S_cm * d_S_cm / 6.0;
  if (n == 1) {
    g.M_g = m_S;
    g.I_perp_g_cm2 = 0.1 * m_S * d_S_cm * d_S_cm;  // solid sphere; irrelevant (no torque)
    g.I_par_g_cm2 = g.I_perp_g_cm2;                // the same about every axis
  } else {
    const double M_cyl = std::numbers::pi * d_S_cm * d_S_cm * l_cm * mat.rho_g_cm3 / 4.0;
    g.M_g = mass.mass_sum_of_spheres ? n * m_S : M_cyl;
    if (mass.inertia_sum_of_spheres) {
      // Point masses on the axis plus each constituent's own 2/5 m (d/2)^2.
      double s2 = 0;
      for (double s : g.offsets_d_L) s2 += s * s;
      g.I_perp_g_cm2 = m_S * (s2 * mat.d_L_cm * mat.d_L_cm + n * d_S_cm * d_S_cm / 10.0);
      g.I_par_g_cm2 = m_S * n * d_S_cm * d_S_cm / 10.0;  // each sphere's 2/5 m (d_S/2)^2
    } else {
      // The cylinder's own inertia whatever the mass model: the two choices stay independent.
      g.I_perp_g_cm2 = M_cyl * (l_cm * l_cm / 12.0 + d_S_cm * d_S_cm / 16.0);
      g.I_par_g_cm2 = M_cyl * d_S_cm * d_S_cm / 8.0;  // solid cylinder: M (d_S/2)^2 / 2
    }
  }
  g.mass_model = mass;
  const double m_L = mat.m_L_g();
  g.M_m_L = g.M_g / m_L;
  g.I_perp_m_L_d_L2 = g.I_perp_g_cm2 / (m_L * mat.d_L_cm * mat.d_L_cm);
  g.I_par_m_L_d_L2 = g.I_par_g_cm2 / (m_L * mat.d_L_cm * mat.d_L_cm);

  g.contact_model = contact;
  g.contact = contact_timing(m_L * m_S / (m_L + m_S), mat, contact);
  g.dt_s = g.contact.t_c_dt_s * dt_fraction;
  g.dt_T = g.dt_s / mat.T_s();
  return g;
}

double round12(double x) {
  if (!std::isfinite(x)) return x;
  char buf[48];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 12);
  double y = 0.0;
  std::from_chars(buf, r.ptr, y);
  return y == 0.0 ? 0.0 : y;  // fold -0
}

double Lstar_key(double A, double R) { return round12(A / R); }
double A_of_Lstar(double Lstar, double R) { return round12(Lstar * R); }

}  // namespace rodperc
