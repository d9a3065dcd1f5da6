#pragma once
// The per-task summary object of `rodperc summary --json` (also for `status` and `index`).
#include <nlohmann/json.hpp>

#include "dem/task.hpp"
#include "store/store.hpp"

namespace rodperc::cli {

// Keys: id, status, R, Lstar, A, n, seed, bed_id, rods, delta [d_L], l [d_L], e, t_c_s, dt [T],
// t_end [T], attempts, failure_reason (failed); with a result also rods_done, steps, rod_steps,
// t_reached, trapped, trapped_fraction, Z_trapped {Z: count}, distinct_trapped, trap_depth_mean
// [d_L] (null if none), false_stops, entered, vp, vp_err [V] (null if no fit), vp_reason,
// vp_points, percolating_samples, Z_mean_percolating, Z_mean_in_contact, Krot_over_Ktra, wall_s.
nlohmann::json task_summary_json(const store::TaskLayout& t, const store::TaskStatus& st,
                                 const TaskResult* result);

}  // namespace rodperc::cli
