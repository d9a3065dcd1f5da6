#include "index/index_parameters.hpp"

#include <limits>
#include <string>

namespace rodperc::index {

namespace {
// A member of one of IndexParams' members, as a table line's member.
#define RP_NESTED(KIND, MEMBER)                                                         \
  NestedMember<IndexParams> {                                                           \
    KIND, [](const IndexParams& p) { return static_cast<double>(p.MEMBER); },           \
        [](IndexParams& p, double v) { p.MEMBER = static_cast<decltype(p.MEMBER)>(v); } \
  }
constexpr ParamKind kReal = ParamKind::Real;
constexpr ParamKind kInt = ParamKind::Integer;
constexpr ParamRange at_least(double lo) {
  return closed_range(lo, std::numeric_limits<double>::infinity());
}
}  // namespace

const std::vector<Parameter<IndexParams>>& index_parameters() {
  using P = Parameter<IndexParams>;
  using I = IndexParams;
  // Recorded, not options, unless a CLI name is given: the attribute names are not option
  // names (vp_skip_after_entry_T is --vp-skip-entry).
  static const std::vector<P> t = {
      P{.name = "R_p",
        .unit = "1",
        .member = &I::R_p,
        .range = kAnyFinite,
        .help = "collapse v_p / sqrt(R - R_p)",
        .cli = "--R-p"},
      P{.name = "R_t",
        .unit = "1",
        .member = &I::R_t,
        .range = kAnyFinite,
        .help = "sphere trapping threshold sqrt(3)/(2 - sqrt(3)); no L*_c at R <= R_t",
        .cli = kNoCli,
        .default_text = "6.464"},
      P{.name = "vp_skip_after_entry_T",
        .unit = "T",
        .member = RP_NESTED(kReal, vp.skip_after_entry_T),
        .range = non_negative_range(),
        .help = "v_p: fit from the first bin with mean tau >= this (the entry transient left "
                "out)",
        .cli = "--vp-skip-entry"},
      P{.name = "vp_min_depth_d_L",
        .unit = "d_L",
        .member = RP_NESTED(kReal, vp.min_depth_d_L),
        .range = non_negative_range(),
        .help = "v_p: ... and mean z_bar below -this",
        .cli = kNoCli},
      P{.name = "vp_min_rods_per_point",
        .unit = "1",
        .member = RP_NESTED(kInt, vp.min_rods_per_point),
        .range = at_least(1),
        .help = "v_p: smallest bin fitted (and stored in zbar_*)",
        .cli = kNoCli},
      P{.name = "vp_min_rod_fraction",
        .unit = "1",
        .member = RP_NESTED(kReal, vp.min_rod_fraction),
        .range = {0, 1, false, true},
        .help = "v_p: bins holding fewer than this share of the entered rods are not fitted",
        .cli = "--vp-min-rod-fraction"},
      P{.name = "vp_jackknife_groups",
        .unit = "1",
        .member = RP_NESTED(kInt, vp.jackknife_groups),
        .range = at_least(2),
        .help = "v_p: jackknife groups of rods",
        .cli = kNoCli},
      P{.name = "trap_min_trapped",
        .unit = "1",
        .member = RP_NESTED(kInt, trap.min_trapped),
        .range = at_least(1),
        .help = "lambda: arrested rods needed in the fitted range",
        .cli = kNoCli},
      P{.name = "trap_min_at_risk",
        .unit = "1",
        .member = RP_NESTED(kInt, trap.min_at_risk),
        .range = at_least(1),
        .help = "lambda: the fitted range ends where fewer rods are at risk",
        .cli = kNoCli},
      P{.name = "trap_min_points",
        .unit = "1",
        .member = RP_NESTED(kInt, trap.min_points),
        .range = at_least(2),
        .help = "lambda: depth cells of the fit, at least",
        .cli = kNoCli},
      P{.name = "trap_max_points",
        .unit = "1",
        .member = RP_NESTED(kInt, trap.max_points),
        .range = at_least(2),
        .help = "lambda: depth cells of the fit, at most",
        .cli = kNoCli},
      P{.name = "regime_depth_multiple",
        .unit = "1",
        .member = RP_NESTED(kReal, regime.depth_multiple),
        .range = positive_range(),
        .help = "regime: m, lambda's 95% interval against m x the depth percolated",
        .cli = "--regime-multiple"},
      P{.name = "regime_confidence",
        .unit = "1",
        .member = RP_NESTED(kReal, regime.confidence),
        .range = open_range(0, 1),
        .help = "regime: confidence of lambda's interval",
        .cli = kNoCli},
      P{.name = "critical_min_points",
        .unit = "1",
        .member = RP_NESTED(kInt, critical.min_points),
        .range = at_least(3),
        .help = "L*_c: trapping points needed (2 parameters + 1 degree of freedom)",
        .cli = kNoCli},
      P{.name = "stop_speed_eps_d_L",
        .unit = "d_L",
        .member = RP_NESTED(kReal, stop_speed.stop_eps_d_L),
        .range = positive_range(),
        .help = "s_d: alignment at the sample from which z stays within this of its last value",
        .cli = "--stop-eps"},
      P{.name = "stop_speed_fraction",
        .unit = "1",
        .member = RP_NESTED(kReal, stop_speed.speed_fraction),
        .range = open_range(0, 1),
        .help = "s_d: where the aligned mean speed falls below this fraction of the approach "
                "speed",
        .cli = "--stop-speed-fraction"},
      P{.name = "stop_speed_approach_lo_d_L",
        .unit = "d_L",
        .member = RP_NESTED(kReal, stop_speed.approach_lo_d_L),
        .range = non_negative_range(),
        .help = "s_d: approach range, lowest height above the arrest point",
        .cli = kNoCli},
      P{.name = "stop_speed_approach_hi_d_L",
        .unit = "d_L",
        .member = RP_NESTED(kReal, stop_speed.approach_hi_d_L),
        .range = positive_range(),
        .help = "s_d: approach range, highest height above the arrest point",
        .cli = kNoCli,
        .lo_is = "stop_speed_approach_lo_d_L"},
      P{.name = "stop_speed_smooth_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop_speed.smooth_T),
        .range = positive_range(),
        .help = "s_d: window of the local speed",
        .cli = kNoCli},
      P{.name = "stop_speed_before_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop_speed.before_T),
        .range = positive_range(),
        .help = "s_d: aligned curve from dt = -this to 0",
        .cli = kNoCli},
      P{.name = "stop_speed_min_fraction",
        .unit = "1",
        .member = RP_NESTED(kReal, stop_speed.min_fraction),
        .range = closed_range(0, 1),
        .help = "s_d: smallest bin, as a share of the aligned rods",
        .cli = kNoCli},
      P{.name = "stop_speed_skip_after_entry_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop_speed.skip_after_entry_T),
        .range = non_negative_range(),
        .help = "s_d: samples before entry + this are left out",
        .cli = kNoCli},
      P{.name = "stop_speed_min_rods",
        .unit = "1",
        .member = RP_NESTED(kInt, stop_speed.min_rods),
        .range = at_least(1),
        .help = "s_d: aligned rods needed",
        .cli = kNoCli},
      P{.name = "stop_speed_min_approach_points",
        .unit = "1",
        .member = RP_NESTED(kInt, stop_speed.min_approach_points),
        .range = at_least(2),
        .help = "s_d: approach points needed",
        .cli = kNoCli},
      P{.name = "stop_speed_jackknife_groups",
        .unit = "1",
        .member = RP_NESTED(kInt, stop_speed.jackknife_groups),
        .range = at_least(2),
        .help = "s_d: jackknife groups of rods",
        .cli = kNoCli},
      P{.name = "stop_before_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop.before_T),
        .range = positive_range(),
        .help = "s_d_model: aligned curve from dt = -this",
        .cli = kNoCli},
      P{.name = "stop_after_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop.after_T),
        .range = non_negative_range(),
        .help = "s_d_model: ... to dt = +this (shown, not fitted)",
        .cli = kNoCli},
      P{.name = "stop_skip_after_entry_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop.skip_after_entry_T),
        .range = non_negative_range(),
        .help = "s_d_model: samples before entry + this are left out",
        .cli = kNoCli},
      P{.name = "stop_fit_window_T",
        .unit = "T",
        .member = RP_NESTED(kReal, stop.fit_window_T),
        .range = positive_range(),
        .help = "s_d_model: linear approach needed before the departure",
        .cli = kNoCli},
      P{.name = "stop_fit_min_fraction",
        .unit = "1",
        .member = RP_NESTED(kReal, stop.fit_min_fraction),
        .range = closed_range(0, 1),
        .help = "s_d_model: smallest fitted bin, as a share of the aligned rods",
        .cli = kNoCli},
      P{.name = "stop_min_rods",
        .unit = "1",
        .member = RP_NESTED(kInt, stop.min_rods),
        .range = at_least(1),
        .help = "s_d_model: aligned rods needed",
        .cli = kNoCli},
      P{.name = "stop_min_fit_points",
        .unit = "1",
        .member = RP_NESTED(kInt, stop.min_fit_points),
        .range = at_least(2),
        .help = "s_d_model: fit points needed",
        .cli = kNoCli},
      P{.name = "stop_jackknife_groups",
        .unit = "1",
        .member = RP_NESTED(kInt, stop.jackknife_groups),
        .range = at_least(2),
        .help = "s_d_model: jackknife groups of rods",
        .cli = kNoCli},
  };
  return t;
}
#undef RP_NESTED

void validate_index_params(const IndexParams& p) {
  check_ranges(p, index_parameters(), "index.");
  if (!(p.stop_speed.approach_hi_d_L > p.stop_speed.approach_lo_d_L))
    throw InputError(
        "index.stop_speed_approach_hi_d_L = " + param_number_text(p.stop_speed.approach_hi_d_L) +
        " is invalid: need stop_speed_approach_hi_d_L > stop_speed_approach_lo_d_L = " +
        param_number_text(p.stop_speed.approach_lo_d_L));
}

std::string index_parameter_markdown() {
  std::string t =
      "| attribute of `/index` | default | valid | unit | `rodperc index` | meaning |\n"
      "|---|---|---|---|---|---|\n";
  for (const auto& p : index_parameters()) {
    const std::string cli = cli_option(p);
    t += "| `" + std::string(p.name) + "` | " + default_text(p) + " | " + describe_valid(p) +
         " | " + p.unit + " | " + (cli.empty() ? std::string() : "`" + cli + "`") + " | " + p.help +
         " |\n";
  }
  return t;
}

}  // namespace rodperc::index
