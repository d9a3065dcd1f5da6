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
  return c;
}

}  // namespace rodperc
