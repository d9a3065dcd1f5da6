#include "core/material_parameters.hpp"

namespace rodperc {

const std::vector<Parameter<Material>>& material_parameters() {
  using P = Parameter<Material>;
  using M = Material;
  static const std::vector<P> t = {
      P{.name = "d_L_cm",
        .unit = "cm",
        .member = &M::d_L_cm,
        .range = positive_range(),
        .help = "bed sphere diameter d_L"},
      P{.name = "rho_g_cm3",
        .unit = "g/cm^3",
        .member = &M::rho_g_cm3,
        .range = positive_range(),
        .help = "density of both species"},
      P{.name = "k_n_dyn_cm",
        .unit = "dyn/cm",
        .member = &M::k_n_dyn_cm,
        .range = positive_range(),
        .help = "normal spring constant k_n"},
      // A negative dashpot feeds energy in: the bed protocol never settles (it ran for minutes).
      P{.name = "gamma_n_g_s",
        .unit = "g/s",
        .member = &M::gamma_n_g_s,
        .range = non_negative_range(),
        .help = "normal dashpot gamma_n (bed-bed contacts must stay underdamped: 4 m_eff k_n > "
                "gamma_n^2)"},
      P{.name = "g_cm_s2",
        .unit = "cm/s^2",
        .member = &M::g_cm_s2,
        .range = positive_range(),
        .help = "gravity, along -z"},
  };
  return t;
}

}  // namespace rodperc
