#pragma once
// `rodperc summary`: one JSON object per task of a store, its inputs and what its result says
// (trapped rods, contact numbers, trap depth, v_p with its error).
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/units.hpp"
#include "dem/task.hpp"
#include "store/store.hpp"

namespace rodperc::app {

// Keys: id, status, R, Lstar, A, n, seed, bed_id, rods, delta [d_L], l [d_L], e, t_c_s, dt [T],
// t_end [T], attempts, failure_reason (failed); with a result also rods_done, steps, rod_steps,
// t_reached, trapped, trapped_fraction, Z_trapped {Z: count}, distinct_trapped, trap_depth_mean
// [d_L] (null if none), false_stops, entered, vp, vp_err [V] (null if no fit), vp_reason,
// vp_points, percolating_samples, Z_mean_percolating, Z_mean_in_contact, Krot_over_Ktra, wall_s.
nlohmann::json task_summary_json(const store::TaskLayout& t, const store::TaskStatus& st,
                                 const TaskResult* result);

struct StoreSummary {
  std::string kind, code_version;
  int format_version = 0;
  Material material;
  std::size_t total = 0;                           // tasks in the store
  std::map<std::string, int> counts;               // by state: done, failed, pending, corrupt
  nlohmann::json tasks = nlohmann::json::array();  // task_summary_json of each task listed
};

// Verifies every task of the store at `path` and summarises the finished (done or failed)
// ones; with `all`, the pending and corrupt ones too (without results).
StoreSummary summarize_store(const std::string& path, bool all);

}  // namespace rodperc::app
