// rodperc summary: one line (or one JSON object) per finished task of a store.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/store_summary.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"

namespace rodperc::cli {

int cmd_summary(const std::vector<std::string>& argv) {
  Args a("summary", "rodperc summary FILE [--json] [--all]",
         "Prints the finished (done or failed) tasks of a store: inputs, trapped rods, contact\n"
         "numbers at trap, mean trap depth [d_L], percolation velocity v_p [V = sqrt(g d_L)]\n"
         "with its standard error, wall time. Every task's data are verified against its\n"
         "checksum first.");
  a.positional("FILE", "a store written by rodperc run or rodperc sweep")
      .flag("--json",
            "one JSON object {\"tasks\": [...]} on stdout (NaN and missing values are null)")
      .flag("--all", "list pending and corrupt tasks too");
  if (!a.parse(argv)) return 0;
  const app::StoreSummary s = app::summarize_store(a.str("FILE"), a.has("--all"));
  if (a.has("--json")) {
    nlohmann::json out;
    out["store"] = a.str("FILE");
    out["kind"] = s.kind;
    out["format_version"] = s.format_version;
    out["code_version"] = s.code_version;
    out["units"] = {{"length", "d_L"},
                    {"time", "T = sqrt(d_L/g)"},
                    {"velocity", "V = sqrt(g d_L)"},
                    {"d_L_cm", s.material.d_L_cm},
                    {"T_s", s.material.T_s()},
                    {"V_cm_s", s.material.V_cm_s()}};
    // The unit of every number a task entry holds ("1": a count or a dimensionless ratio).
    out["task_units"] = {{"R", "1"},
                         {"Lstar", "1"},
                         {"A", "1"},
                         {"n", "1"},
                         {"seed", "1"},
                         {"rods", "1"},
                         {"delta", "d_L"},
                         {"l", "d_L"},
                         {"e", "1"},
                         {"t_c_s", "s"},
                         {"dt", "T"},
                         {"t_end", "T"},
                         {"attempts", "1"},
                         {"rods_done", "1"},
                         {"steps", "1"},
                         {"rod_steps", "1"},
                         {"t_reached", "T"},
                         {"trapped", "1"},
                         {"arrested", "1"},
                         {"caged", "1"},
                         {"unpaused", "1"},
                         {"trapped_fraction", "1"},
                         {"Z_trapped", "1 (rods per contact count)"},
                         {"distinct_trapped", "1 (rods per count of distinct bed spheres)"},
                         {"trap_depth_mean", "d_L"},
                         {"false_stops", "1"},
                         {"entered", "1"},
                         {"vp", "V"},
                         {"vp_err", "V"},
                         {"vp_points", "1"},
                         {"percolating_samples", "1"},
                         {"Z_mean_percolating", "1"},
                         {"Z_mean_in_contact", "1"},
                         {"Krot_over_Ktra", "1"},
                         {"wall_s", "s"}};
    out["counts"] = s.counts;
    out["tasks"] = s.tasks;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu tasks (%d done, %d failed, %d pending, %d corrupt), code %s\n",
              a.str("FILE").c_str(), s.total, s.counts.at("done"), s.counts.at("failed"),
              s.counts.at("pending"), s.counts.at("corrupt"), s.code_version.c_str());
  std::printf("%-16s %6s %6s %6s %3s %6s %6s %8s %6s %9s %-16s %8s %s\n", "id", "R", "L*", "A", "n",
              "seed", "rods", "trapped", "caged", "depth", "vp +- err [V]", "wall_s", "status");
  for (const auto& j : s.tasks) {
    auto f = [&](const char* k, const char* fmt) {
      char b[64];
      if (!j.contains(k) || j[k].is_null()) return std::string("-");
      std::snprintf(b, sizeof b, fmt, j[k].get<double>());
      return std::string(b);
    };
    std::string vp = "-";
    if (j.contains("vp") && !j["vp"].is_null()) vp = f("vp", "%.4f") + " +- " + f("vp_err", "%.4f");
    std::printf("%-16s %6s %6s %6s %3d %6llu %6d %8s %6s %9s %-16s %8s %s\n",
                j["id"].get<std::string>().c_str(), f("R", "%.3g").c_str(),
                f("Lstar", "%.3g").c_str(), f("A", "%.3g").c_str(), j["n"].get<int>(),
                static_cast<unsigned long long>(j["seed"].get<std::uint64_t>()),
                j["rods"].get<int>(),
                j.contains("trapped") ? std::to_string(j["trapped"].get<int>()).c_str() : "-",
                j.contains("caged") ? std::to_string(j["caged"].get<int>()).c_str() : "-",
                f("trap_depth_mean", "%.2f").c_str(), vp.c_str(), f("wall_s", "%.1f").c_str(),
                j["status"].get<std::string>().c_str());
  }
  return 0;
}

}  // namespace rodperc::cli
