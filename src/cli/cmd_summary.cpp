// rodperc summary: one line (or one JSON object) per finished task of a store.
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/task_summary.hpp"
#include "index/percolation_velocity.hpp"
#include "store/store.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc::cli {

namespace {

nlohmann::json num_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json task_summary_json(const store::TaskLayout& t, const store::TaskStatus& st,
                                 const TaskResult* r) {
  using nlohmann::json;
  json j;
  j["id"] = t.id;
  j["status"] = store::to_string(st.state);
  j["R"] = t.input.size_ratio;
  j["Lstar"] = Lstar_key(t.input.A, t.input.size_ratio);
  j["A"] = t.input.A;
  j["n"] = t.input.n;
  j["seed"] = t.input.seed;
  j["bed_id"] = t.bed_id;
  j["rods"] = t.n_rods;
  j["delta"] = t.geometry.delta_d_L;
  j["l"] = t.geometry.l_d_L;
  j["e"] = t.geometry.contact.e;
  j["t_c_s"] = t.geometry.contact.t_c_s;
  j["dt"] = t.geometry.dt_T;
  j["t_end"] = t.input.run.t_end_T;
  j["attempts"] = st.attempts;
  if (st.state == store::TaskState::Failed) j["failure_reason"] = st.detail;
  if (st.state == store::TaskState::Corrupt) j["corrupt_reason"] = st.detail;
  if (!r) return j;
  j["rods_done"] = r->rods.size();
  j["steps"] = r->steps;
  j["rod_steps"] = r->rod_steps;
  j["t_reached"] = r->t_reached_T;
  j["trapped"] = r->trapped_count();
  j["arrested"] = r->arrested_count();
  j["caged"] = r->caged_count();
  j["unpaused"] = r->unpaused_count();
  j["trapped_fraction"] =
      r->rods.empty() ? json(nullptr) : json(double(r->trapped_count()) / double(r->rods.size()));
  std::map<int, int> Z, distinct;
  int false_stops = 0, entered = 0;
  for (const RodResult& rr : r->rods) {
    if (rr.trapped) {
      ++Z[rr.Z_trap];
      ++distinct[rr.distinct_trap];
    }
    false_stops += rr.false_stops;
    entered += rr.entry_time_T >= 0 ? 1 : 0;
  }
  json jz = json::object(), jd = json::object();
  for (auto [k, v] : Z) jz[std::to_string(k)] = v;
  for (auto [k, v] : distinct) jd[std::to_string(k)] = v;
  j["Z_trapped"] = jz;
  j["distinct_trapped"] = jd;
  j["trap_depth_mean"] = num_or_null(r->trap_depth_mean_d_L());
  j["false_stops"] = false_stops;
  j["entered"] = entered;
  const PercolationVelocity vp = percolation_velocity(*r);
  j["vp"] = vp.ok ? num_or_null(vp.vp_V) : json(nullptr);
  j["vp_err"] = vp.ok ? num_or_null(vp.vp_err_V) : json(nullptr);
  j["vp_reason"] = vp.ok ? json(nullptr) : json(vp.reason);
  j["vp_points"] = vp.points;
  const double ns = static_cast<double>(r->perc.samples);
  j["percolating_samples"] = r->perc.samples;
  j["Z_mean_percolating"] = num_or_null(ns > 0 ? r->perc.Z_sum / ns : NAN);
  j["Z_mean_in_contact"] = num_or_null(
      r->perc.samples_in_contact > 0 ? r->perc.Z_sum / double(r->perc.samples_in_contact) : NAN);
  j["Krot_over_Ktra"] = num_or_null(r->Krot_over_Ktra());
  j["wall_s"] = r->wall_s;
  return j;
}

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
  store::StoreReader rd(a.str("FILE"));
  const store::StoreInfo& info = rd.info();
  const bool all = a.has("--all");
  nlohmann::json tasks = nlohmann::json::array();
  std::map<std::string, int> counts{{"done", 0}, {"failed", 0}, {"pending", 0}, {"corrupt", 0}};
  for (std::size_t row = 0; row < info.tasks.size(); ++row) {
    const store::TaskStatus st = rd.verify_task(static_cast<int>(row));
    ++counts[store::to_string(st.state)];
    const bool finished =
        st.state == store::TaskState::Done || st.state == store::TaskState::Failed;
    if (!finished && !all) continue;
    if (finished) {
      const TaskResult r = rd.read_task(static_cast<int>(row));
      tasks.push_back(task_summary_json(info.tasks[row], st, &r));
    } else {
      tasks.push_back(task_summary_json(info.tasks[row], st, nullptr));
    }
  }
  if (a.has("--json")) {
    nlohmann::json out;
    out["store"] = a.str("FILE");
    out["kind"] = info.kind;
    out["format_version"] = info.format_version;
    out["code_version"] = info.code_version;
    out["units"] = {{"length", "d_L"},
                    {"time", "T = sqrt(d_L/g)"},
                    {"velocity", "V = sqrt(g d_L)"},
                    {"d_L_cm", info.material.d_L_cm},
                    {"T_s", info.material.T_s()},
                    {"V_cm_s", info.material.V_cm_s()}};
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
    out["counts"] = counts;
    out["tasks"] = tasks;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu tasks (%d done, %d failed, %d pending, %d corrupt), code %s\n",
              a.str("FILE").c_str(), info.tasks.size(), counts["done"], counts["failed"],
              counts["pending"], counts["corrupt"], info.code_version.c_str());
  std::printf("%-16s %6s %6s %6s %3s %6s %6s %8s %6s %9s %-16s %8s %s\n", "id", "R", "L*", "A", "n",
              "seed", "rods", "trapped", "caged", "depth", "vp +- err [V]", "wall_s", "status");
  for (const auto& j : tasks) {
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
