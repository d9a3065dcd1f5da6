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
