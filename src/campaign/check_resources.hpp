#pragma once
// The resource check before a campaign or a task runs: the store on the disk, the largest
// task in a worker's memory (estimated by resources.hpp).
#include <cstddef>
#include <string>

#include "campaign/resources.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

// InputError when a worker's largest task does not fit this node's memory (workers_here
// workers share it); RuntimeFailure when a new store does not fit the free disk at
// store_path. The same check as `rodperc plan --store`.
void check_resources(const SweepSpec& spec, const TaskTable& table, const std::string& manifest,
                     const std::string& store_path, int workers_here, bool store_exists,
                     const std::string& who = "sweep");
// The same check from resources already estimated (estimate_resources(layout_of(...))) for a
// table of n_tasks tasks.
void check_resources(const Resources& r, std::size_t n_tasks, const std::string& store_path,
                     int workers_here, bool store_exists, const std::string& who);

}  // namespace rodperc::campaign
