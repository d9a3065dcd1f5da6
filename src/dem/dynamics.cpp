#include "dem/dynamics.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace rodperc {

DynamicsParams make_dynamics(const RodGeometry& geom, const Material& mat, bool clip_attractive,
                             double skin_d_L, double max_overlap_fraction, double mu,
                             double kt_ratio, double gammat_ratio) {
  DynamicsParams p;
  p.law = LinearSpringDashpot{mat.k_n_reduced(), mat.gamma_n_reduced(), clip_attractive};
  if (!(mu >= 0) || !std::isfinite(mu))
    throw InputError("mu = " + std::to_string(mu) + " is invalid: need a finite mu >= 0");
  if (mu > 0) {
    if (!(kt_ratio > 0) || !std::isfinite(kt_ratio))
      throw InputError("kt_ratio = " + std::to_string(kt_ratio) +
                       " is invalid: need k_t / k_n > 0");
    if (!(gammat_ratio >= 0) || !std::isfinite(gammat_ratio))
      throw InputError("gammat_ratio = " + std::to_string(gammat_ratio) +
                       " is invalid: need gamma_t / gamma_n >= 0");
    p.tangential = TangentialSpringDashpot{kt_ratio * p.law.k_n, gammat_ratio * p.law.gamma_n, mu};
    if (!(geom.I_par_m_L_d_L2 > 0)) throw InputError("friction needs the axial inertia I_par > 0");
  }
  p.contact = geom.contact_model;
  p.alpha_ref_d_L = geom.contact.alpha_ref_cm / mat.d_L_cm;
  p.gravity = 1.0;
  p.dt_T = geom.dt_T;
  if (!(skin_d_L > 0) || skin_d_L > 1.0)
    throw InputError("skin_d_L = " + std::to_string(skin_d_L) +
                     " is invalid: need 0 < skin <= 1 d_L");
  p.skin_d_L = skin_d_L;
  p.max_overlap_d_L = max_overlap_fraction * geom.d_S_d_L;
  return p;
}

}  // namespace rodperc
