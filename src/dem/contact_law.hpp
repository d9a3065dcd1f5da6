#pragma once
// The contact laws as small policies (HOOMD-style evaluators) that the one rod step
// (src/dem/rod_step.hpp) calls per contact, on any lane type. Units: reduced (m_L, d_L, T).
// docs/physics.md section 3 (normal laws), 3.1 (tangential), 3.2 (Hertz).
#include <cmath>
#include <cstdint>

namespace rodperc {

// The normal law's parameters (docs/physics.md section 3): the spring k_n and dashpot gamma_n of
// f = k_n alpha + gamma_n alpha_dot along n (HookeLaw; HertzLaw scales both). Unclipped by
// default: the slightly attractive tail at the end of a contact is what makes
// e = exp(-gamma_n t_c / (2 m_eff)) exact for a head-on collision.
struct LinearSpringDashpot {
  double k_n;      // m_L g / d_L
  double gamma_n;  // m_L / T
  bool clip_attractive = false;
};

// Tangential linear spring-dashpot with a Coulomb limit and contact history (Cundall & Strack
// 1979, Geotechnique 29, 47; as LAMMPS' pair gran/hooke/history and MercuryDPM's
// LinearViscoelasticFrictionSpecies), docs/physics.md section 3.1. mu = 0 switches it off: the
// task then runs the frictionless step. Per evaluation, with v_t the tangential velocity of the
// contact point:
// clang-format off
//   xi   <- |xi| (xi - (xi.n) n) / |xi - (xi.n) n|   (the spring rotated into the tangent plane)
//   xi   <- xi + v_t dt
//   F_t   = -k_t xi - gamma_t v_t
//   |F_t| > mu |F_n|:  F_t <- mu |F_n| F_t / |F_t|,  xi <- -(F_t + gamma_t v_t) / k_t
// clang-format on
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

// The normal laws as step policies. normal() gives the force along n (positive: repulsive) of a
// contact of overlap alpha and overlap rate alpha_dot with a sphere at `reach` = (d_S + d_j)/2;
// `scale` receives the factor the tangential law's k_t and gamma_t take (Hertz only).
// potential() is the elastic energy of a contact, for the energy checks.
struct HookeLaw {
  static constexpr bool kScaled = false;
  static constexpr const char* kName = "hooke";
  template <class O, class P, class B>
  static B normal(const P& p, const B& alpha, const B& alpha_dot, const B&, B&) {
    B f = B(p.k_n) * alpha + B(p.gamma_n) * alpha_dot;
    if (p.clip_attractive) f = O::select(f < B(0.0), B(0.0), f);
    return f;
  }
  template <class P>
  static double potential(const P& p, double alpha, double) {
    return 0.5 * p.k_n * alpha * alpha;
  }
  template <class P>
  static double factor(const P&, double, double) {
    return 1.0;
  }
};

// Hertz (LAMMPS pair gran/hertz/history, its damping included): the Hooke force times
// sqrt(alpha R_eff / (alpha_ref R_ref)), with R_eff = r_S r_j / (r_S + r_j) of the contact, R_ref
// that of a bed sphere of d_L and alpha_ref the Hooke peak overlap at the reference speed
// (docs/physics.md section 3.2): k_n and gamma_n keep their meaning at that overlap, and a
// polydisperse bed's larger spheres are stiffer, as Hertz has it.
struct HertzLaw {
  static constexpr bool kScaled = true;
  static constexpr const char* kName = "hertz";
  template <class O, class P, class B>
  static B normal(const P& p, const B& alpha, const B& alpha_dot, const B& reach, B& scale) {
    // hertz_c alpha (reach - r_S) / reach = alpha R_eff / (alpha_ref R_ref).
    scale = O::sqrt(B(p.hertz_c) * alpha * (reach - B(p.radius)) / reach);
    B f = scale * (B(p.k_n) * alpha + B(p.gamma_n) * alpha_dot);
    if (p.clip_attractive) f = O::select(f < B(0.0), B(0.0), f);
    return f;
  }
  template <class P>
  static double potential(const P& p, double alpha, double reach) {
    // The integral of k_n scale(alpha) alpha, scale ~ alpha^(1/2): (2/5) k_n scale alpha^2.
    return 0.4 * p.k_n * factor(p, alpha, reach) * alpha * alpha;
  }
  template <class P>
  static double factor(const P& p, double alpha, double reach) {
    return std::sqrt(p.hertz_c * alpha * (reach - p.radius) / reach);
  }
};

}  // namespace rodperc
