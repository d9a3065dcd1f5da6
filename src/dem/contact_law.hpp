#pragma once
// Normal contact laws as small evaluator structs (HOOMD-style): the step loop calls
// law.force(alpha, alpha_dot) and knows nothing else. Units: reduced (m_L, d_L, T).
#include <algorithm>

namespace rodperc {

// Linear spring-dashpot, docs/physics.md section 3: f = k_n alpha + gamma_n alpha_dot along n.
// Unclipped by default: the slightly attractive tail at the end of a contact is what makes
// e = exp(-gamma_n t_c / (2 m_eff)) exact for a head-on collision.
struct LinearSpringDashpot {
  double k_n;      // m_L g / d_L
  double gamma_n;  // m_L / T
  bool clip_attractive = false;

  double force(double alpha, double alpha_dot) const {
    const double f = k_n * alpha + gamma_n * alpha_dot;
    return clip_attractive ? std::max(f, 0.0) : f;
  }
};

}  // namespace rodperc

namespace rodperc {

// Tangential linear spring-dashpot with a Coulomb limit and contact history (Cundall & Strack
// 1979, Geotechnique 29, 47; as LAMMPS' pair gran/hooke/history and MercuryDPM's
// LinearViscoelasticFrictionSpecies), docs/physics.md section 3.1. mu = 0 switches it off: the
// integrator then runs the frictionless code path unchanged.
//   xi    <- |xi| (xi - (xi.n) n) / |xi - (xi.n) n|   (the spring rotated into the tangent plane)
//   xi    <- xi + v_t dt                              (v_t: tangential velocity of the contact
//   point) F_t    = -k_t xi - gamma_t v_t |F_t| > mu |F_n|:  F_t <- mu |F_n| F_t / |F_t|,  xi <-
//   -(F_t + gamma_t v_t) / k_t
// The last line keeps spring and dashpot consistent at the Coulomb limit (LAMMPS' rescaling of
// the shear history): sliding leaves the spring at the length that gives the limiting force.
struct TangentialSpringDashpot {
  double k_t = 0;      // m_L g / d_L
  double gamma_t = 0;  // m_L / T
  double mu = 0;       // sliding (and static) friction coefficient

  // Default ratios. k_t / k_n = 2/7: LAMMPS pair gran (Kt = NULL) and Silbert et al. 2001
  // (Phys. Rev. E 64, 051302); it makes the tangential period of a sphere (m_t = 2/7 m) equal
  // the normal one. gamma_t / gamma_n = 1/2: LAMMPS pair gran (gamma_t = NULL).
  static constexpr double kDefaultKtRatio = 2.0 / 7.0;
  static constexpr double kDefaultGammatRatio = 0.5;
};

}  // namespace rodperc
