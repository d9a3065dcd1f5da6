#pragma once
// Physical parameters (CGS, as in the paper) and the dimensionless scales of the store.
// Internally every kernel works in reduced units: length d_L, time T = sqrt(d_L/g),
// mass m_L = rho pi d_L^3 / 6 (one bed sphere). Forces are then in m_L g, g = 1.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace rodperc {

struct Material {
  double d_L_cm = 0.2;        // bed sphere diameter [cm]
  double rho_g_cm3 = 1.0;     // density of both species [g/cm^3]
  double k_n_dyn_cm = 1e5;    // normal spring [dyn/cm]
  double gamma_n_g_s = 0.47;  // normal dashpot [g/s]
  double g_cm_s2 = 981.0;     // gravity [cm/s^2], along -z

  double T_s() const { return std::sqrt(d_L_cm / g_cm_s2); }
  double V_cm_s() const { return std::sqrt(g_cm_s2 * d_L_cm); }
  double m_L_g() const { return rho_g_cm3 * std::numbers::pi * d_L_cm * d_L_cm * d_L_cm / 6.0; }
  // k_n in reduced units m_L g / d_L.
  double k_n_reduced() const { return k_n_dyn_cm * d_L_cm / (m_L_g() * g_cm_s2); }
  // gamma_n in reduced units m_L / T.
  double gamma_n_reduced() const { return gamma_n_g_s * T_s() / m_L_g(); }
};

// The normal contact law of a task (docs/physics.md sections 3 and 3.2): Hooke, the linear
// spring-dashpot of the paper, or Hertz (LAMMPS pair gran/hertz/history).
enum class ContactModel : std::uint8_t { Hooke, Hertz };

// A contact of two masses, docs/physics.md sections 1 and 3.2. Hooke: the closed forms. Hertz:
// the head-on collision at the reference speed V = sqrt(g d_L), integrated.
struct ContactTiming {
  double m_eff_g;
  double t_c_s;  // contact duration
  double e;      // normal restitution
  // The duration the time step is a fraction of: t_c (Hooke); Hertz contacts shorten as v^-1/5,
  // so there the duration of a collision at kHertzFastestImpact V.
  double t_c_dt_s = 0;
  // Hertz: the overlap at which it has the Hooke stiffness (the undamped Hooke peak overlap at
  // V, V sqrt(m_eff / k_n)) [cm]; 0 for Hooke.
  double alpha_ref_cm = 0;
};

// The fastest impact the Hertz time step resolves (units of V): a free fall of 8 d_L.
constexpr double kHertzFastestImpact = 4.0;

// Throws InputError if the contact is overdamped (4 m_eff k_n <= gamma_n^2).
// InputError naming the field (and its flag / sweep key) when a material constant is not a
// finite positive number (gamma_n: finite, >= 0). contact_timing() calls it.
void validate_material(const Material& mat);
ContactTiming contact_timing(double m_eff_g, const Material& mat);
ContactTiming contact_timing(double m_eff_g, const Material& mat, ContactModel model);

// The head-on collision of a mass m with a fixed sphere under the Hertz law of
// docs/physics.md section 3.2, f = sqrt(x / x_ref) (k x + gamma x'), from speed v_in: the
// contact duration and v_out / v_in (RK4 with 2e4 steps per Hooke period; CGS or reduced alike).
struct HertzCollision {
  double t_c;
  double e;
};
HertzCollision hertz_collision(double m, double k, double gamma, double x_ref, double v_in);

}  // namespace rodperc
