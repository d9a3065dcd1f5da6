#include "core/units.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/material_parameters.hpp"

namespace rodperc {

void validate_material(const Material& m) { check_ranges(m, material_parameters(), "material."); }

ContactTiming contact_timing(double m_eff_g, const Material& mat) {
  validate_material(mat);
  const double disc = 4.0 * m_eff_g * mat.k_n_dyn_cm - mat.gamma_n_g_s * mat.gamma_n_g_s;
  if (!(disc > 0.0)) {
    std::ostringstream os;
    os << "overdamped contact: 4 m_eff k_n = " << 4.0 * m_eff_g * mat.k_n_dyn_cm
       << " must exceed gamma_n^2 = " << mat.gamma_n_g_s * mat.gamma_n_g_s
       << " (m_eff = " << m_eff_g << " g); raise k_n or lower gamma_n";
    throw InputError(os.str());
  }
  ContactTiming c;
  c.m_eff_g = m_eff_g;
  c.t_c_s = 2.0 * std::numbers::pi * m_eff_g / std::sqrt(disc);
  c.e = std::exp(-mat.gamma_n_g_s * c.t_c_s / (2.0 * m_eff_g));
  c.t_c_dt_s = c.t_c_s;
  return c;
}

HertzCollision hertz_collision(double m, double k, double gamma, double x_ref, double v_in) {
  // State (x, v) with x the overlap; the contact starts at x = 0 with x' = v_in and ends when x
  // returns to 0 (the force is not clipped, as the Hooke law's).
  auto acc = [&](double x, double v) {
    return -std::sqrt(std::fmax(x, 0.0) / x_ref) * (k * x + gamma * v) / m;
  };
  const double h = std::numbers::pi * std::sqrt(m / k) / 20000.0;
  double x = 0, v = v_in, t = 0;
  for (long i = 0; i < 100000000L; ++i) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (t > 0 && xn <= 0.0) {
      // The crossing of x = 0 by linear interpolation within the last step.
      const double f = x / (x - xn);
      return {t + f * h, -(v + f * (vn - v)) / v_in};
    }
    x = xn;
    v = vn;
    t += h;
  }
  throw InputError("Hertz contact did not end (overdamped): raise k_n or lower gamma_n");
}

ContactTiming contact_timing(double m_eff_g, const Material& mat, ContactModel model) {
  ContactTiming c = contact_timing(m_eff_g, mat);  // validates, refuses overdamped Hooke
  if (model == ContactModel::Hooke) return c;
  const double V = mat.V_cm_s();
  c.alpha_ref_cm = V * std::sqrt(m_eff_g / mat.k_n_dyn_cm);
  const HertzCollision ref =
      hertz_collision(m_eff_g, mat.k_n_dyn_cm, mat.gamma_n_g_s, c.alpha_ref_cm, V);
  const HertzCollision fast = hertz_collision(m_eff_g, mat.k_n_dyn_cm, mat.gamma_n_g_s,
                                              c.alpha_ref_cm, kHertzFastestImpact * V);
  c.t_c_s = ref.t_c;
  c.e = ref.e;
  c.t_c_dt_s = fast.t_c;
  return c;
}

}  // namespace rodperc
