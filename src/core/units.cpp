#include "core/units.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace rodperc {

void validate_material(const Material& m) {
  auto bad = [](const char* key, const char* flag, double v, const char* need) {
    std::ostringstream os;
    os << "material " << key << " = " << v << " is invalid (" << flag << "): need " << need;
    throw InputError(os.str());
  };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(m.d_L_cm)) bad("d_L_cm", "sweep key material.d_L_cm", m.d_L_cm, "0 < d_L_cm < inf");
  if (!positive(m.rho_g_cm3))
    bad("rho_g_cm3", "sweep key material.rho_g_cm3", m.rho_g_cm3, "0 < rho_g_cm3 < inf");
  if (!positive(m.k_n_dyn_cm))
    bad("k_n_dyn_cm", "--k-n, sweep key material.k_n_dyn_cm", m.k_n_dyn_cm, "0 < k_n < inf dyn/cm");
  // A negative dashpot feeds energy in: the bed protocol never settles (it ran for minutes).
  if (!(m.gamma_n_g_s >= 0) || !std::isfinite(m.gamma_n_g_s))
    bad("gamma_n_g_s", "--gamma-n, sweep key material.gamma_n_g_s", m.gamma_n_g_s,
        "0 <= gamma_n < inf g/s");
  if (!positive(m.g_cm_s2))
    bad("g_cm_s2", "sweep key material.g_cm_s2", m.g_cm_s2, "0 < g < inf cm/s^2");
}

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
