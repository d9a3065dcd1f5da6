#include "dem/run_parameters.hpp"

namespace rodperc {

const std::vector<Parameter<RunParams>>& run_parameters() {
  using P = Parameter<RunParams>;
  using R = RunParams;
  static const std::vector<P> t = {
      // One bound for every input path: 1e8 rods is what a task split into blocks can run
      // (rods_per_block <= 1e8); memory and disk are checked against the task before it runs.
      P{.name = "n_rods",
        .unit = "1",
        .member = &R::n_rods,
        .range = closed_range(1, 1e8),
        .help = "rods of the task",
        .cli = "--rods"},
      P{.name = "t_end_T",
        .unit = "T",
        .member = &R::t_end_T,
        .range = open_closed_range(0, 1e7),
        .help = "end of the run"},
      P{.name = "sample_dt_T",
        .unit = "T",
        .member = &R::sample_dt_T,
        .range = positive_range(),
        .help = "requested trajectory sample interval",
        .hi_is = "t_end_T"},
      // Up to 100 as in RodGeometry: absurd steps are how tests force numerical failures.
      P{.name = "dt_fraction",
        .unit = "1",
        .member = &R::dt_fraction,
        .range = open_closed_range(0, 100),
        .help = "time step dt = t_c * dt_fraction (values near 100 only force numerical "
                "failures in tests)"},
      P{.name = "trap_window_T",
        .unit = "T",
        .member = &R::trap_window_T,
        .range = positive_range(),
        .help = "window of the mean |v_z| trap criterion"},
      P{.name = "trap_threshold_V",
        .unit = "V",
        .member = &R::trap_threshold_V,
        .range = positive_range(),
        .help = "|v_z| trap threshold"},
      P{.name = "confirm_window_T",
        .unit = "T",
        .member = &R::confirm_window_T,
        .range = non_negative_range(),
        .help = "whole-motion confirmation window before freezing a rod"},
      P{.name = "percolating_vz_V",
        .unit = "V",
        .member = &R::percolating_vz_V,
        .range = positive_range(),
        .help = "|v_z| above which a rod in the bed is percolating"},
      P{.name = "percolating_depth_d_L",
        .unit = "d_L",
        .member = &R::percolating_depth_d_L,
        .range = non_negative_range(),
        .help = "percolating: centre below z = -this"},
      P{.name = "clip_attractive",
        .unit = "1",
        .member = &R::clip_attractive,
        .range = kAnyFinite,
        .help = "clip the spring-dashpot force at zero (default: unclipped)"},
      // At most 1 d_L: the candidate list holds the spheres within a skin of the rod, and a
      // skin beyond a bed sphere's diameter only lengthens it; 0 would rebuild it every step.
      P{.name = "skin_d_L",
        .unit = "d_L",
        .member = &R::skin_d_L,
        .range = open_closed_range(0, 1),
        .help = "candidate-list skin"},
      // At most 1000 per rod (12 kB of the store per rod): a quarter of the samples of a default
      // run, and what run_task and `rodperc run` always refused beyond, so no store holds more.
      P{.name = "contact_sample_per_rod",
        .unit = "1",
        .member = &R::contact_sample_per_rod,
        .range = closed_range(0, 1000),
        .help = "contact points sampled per rod (a bounded random sample)",
        .cli = "--contact-samples"},
      P{.name = "max_overlap_fraction",
        .unit = "1",
        .member = &R::max_overlap_fraction,
        .range = positive_range(),
        .help = "overlap / d_S beyond which the task fails (a runaway)"},
      // At least 0.5: the top spheres of a bed of d_L reach 0.5 d_L above z = 0, and a rod
      // dropped lower starts inside them (every task of such a sweep failed).
      P{.name = "drop_gap_d_L",
        .unit = "d_L",
        .member = &R::drop_gap_d_L,
        .range = closed_range(0.5, 1000),
        .help = "initial centre height z = drop_gap + l/2 (the top bed spheres reach 0.5 d_L "
                "above z = 0: a rod dropped lower starts inside them)"},
      P{.name = "eps_arrest_d_L",
        .unit = "d_L",
        .member = &R::eps_arrest_d_L,
        .range = open_closed_range(0, 10),
        .help = "arrest: the centre stays within this of its final position"},
      P{.name = "rest_time_T",
        .unit = "T",
        .member = &R::rest_time_T,
        .range = positive_range(),
        .help = "caged: not trapped but at rest this long at the end of the run"},
      P{.name = "arrest_resolution_T",
        .unit = "T",
        .member = &R::arrest_resolution_T,
        .range = open_closed_range(0, 0.01),
        .help = "interval of the centre positions the arrest time is computed from"},
      P{.name = "unpause_descent_d_L",
        .unit = "d_L",
        .member = &R::unpause_descent_d_L,
        .range = positive_range(),
        .help = "unpaused: descent after a rest of rest_time"},
      P{.name = "mass_sum_of_spheres",
        .unit = "1",
        .member = &R::mass_sum_of_spheres,
        .range = kAnyFinite,
        .help = "rod mass: uniform cylinder (false), or M = n m_S (true, MercuryDPM's clump "
                "tool)",
        .cli = "--mass",
        .choices = {{"cylinder", 0}, {"spheres", 1}}},
      P{.name = "inertia_sum_of_spheres",
        .unit = "1",
        .member = &R::inertia_sum_of_spheres,
        .range = kAnyFinite,
        .help = "rod inertia I_perp: uniform cylinder (false), or the sum of the spheres "
                "m_S (sum s_k^2 + n d_S^2/10) (true)",
        .cli = "--inertia",
        .choices = {{"cylinder", 0}, {"spheres", 1}}},
      P{.name = "trace_rods",
        .unit = "1",
        .member = &R::trace_rods,
        .range = closed_range(0, 1e8),
        .help = "rods with index < trace_rods also store their full trajectory (unwrapped x, y "
                "and the axis per sample, /trace/*, 20 bytes per rod and sample; for rodperc "
                "export)"},
      P{.name = "mu",
        .unit = "1",
        .member = &R::mu,
        .range = closed_range(0, 100),
        .help = "sliding friction coefficient of the tangential spring-dashpot (docs/physics.md "
                "3.1); 0 is the frictionless model, bit for bit"},
      P{.name = "kt_ratio",
        .unit = "1",
        .member = &R::kt_ratio,
        .range = open_closed_range(0, 100),
        .help = "tangential stiffness k_t / k_n (LAMMPS pair gran's default); used when mu > 0",
        .default_text = "2/7"},
      P{.name = "gammat_ratio",
        .unit = "1",
        .member = &R::gammat_ratio,
        .range = closed_range(0, 100),
        .help = "tangential damping gamma_t / gamma_n (LAMMPS pair gran's default); used when "
                "mu > 0"},
      // Added after stores existed: part of a task's inputs only when not Hooke, so every id
      // of a store written before stays what it was.
      P{.name = "contact",
        .unit = "1",
        .member = EnumMember<R>{[](const R& r) { return static_cast<int>(r.contact); },
                                [](R& r, int v) { r.contact = static_cast<ContactModel>(v); }},
        .range = kAnyFinite,
        .help = "normal contact law: hooke, the linear spring-dashpot of the paper, or hertz "
                "(LAMMPS pair gran/hertz/history); part of the task id only when not hooke",
        .id = IdRule::UnlessDefault,
        .choices = {{"hooke", static_cast<int>(ContactModel::Hooke)},
                    {"hertz", static_cast<int>(ContactModel::Hertz)}}},
  };
  return t;
}

void validate_run_params(const RunParams& p) {
  check_ranges(p, run_parameters(), "run.");
  if (!(p.sample_dt_T <= p.t_end_T))
    throw InputError("run.sample_dt_T = " + param_number_text(p.sample_dt_T) +
                     " is invalid: need sample_dt_T <= t_end_T = " + param_number_text(p.t_end_T));
}

const char* contact_model_name(ContactModel m) {
  return m == ContactModel::Hertz ? "hertz" : "hooke";
}

}  // namespace rodperc
