#pragma once
// `rodperc plan`: a sweep validated, expanded and costed (rod-steps, core-hours at a rate
// measured here, the store's bytes, a worker's peak memory), with the checks `rodperc sweep`
// makes before it creates the store; runs nothing, writes at most the task manifest.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "campaign/resources.hpp"
#include "core/output_file.hpp"
#include "store/space.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::app {

struct PlanRequest {
  std::string sweep_path;
  std::string store_path = ".";  // where the store will be (its free space is checked)
  int ranks_per_node = 1;        // workers sharing this node's memory
  double rate_ns = 0;            // > 0: the cost per rod-step [ns]; else measured (about 1 s)
  // Given (checked by the caller before the sweep is read): only the task manifest is
  // written, nothing is costed (SweepPlan::tasks alone is set).
  OutputFile* manifest = nullptr;
};

struct SweepPlan {
  std::size_t tasks = 0;
  std::vector<std::string> skipped;  // invalid combinations the sweep skips
  std::map<double, int> tasks_per_R;
  std::vector<BedKey> beds;  // the beds to build
  double rod_steps = 0;      // an upper bound: trapped rods are frozen
  double ns_per_rod_step = 0;
  bool rate_measured = false;
  double core_hours = 0;
  campaign::Resources resources;  // the store's bytes and a worker's peak memory
  store::SpaceAt space;           // free space where the store goes
  campaign::MemoryLimit memory;   // what this process may use
  std::int64_t traced_rods = 0;
  double trace_bytes = 0;  // of the traces (20 B per sample), part of the store's bytes
  double seconds = 0;      // the plan's own time, the rate measurement included
  std::uint64_t peak_memory_bytes = 0;  // of this process (the master of a sweep holds as much)
};

// InputError for a sweep that expands to no task or whose table cannot fit this process's
// memory, a worker larger than the memory here; RuntimeFailure for a store larger than the free
// space at store_path (the refusals of `rodperc sweep`).
SweepPlan plan_sweep(const PlanRequest& req);

}  // namespace rodperc::app
