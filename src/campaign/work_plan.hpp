#pragma once
// What a campaign has left to run in a store: its units in dispatch order and the counts the
// progress starts from, from every row verified (rank 0).
#include <cstdint>
#include <vector>

#include "campaign/work_unit.hpp"
#include "store/store.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

struct Plan {
  std::vector<WorkUnit> units;     // to run, in dispatch order (largest first)
  std::vector<int> rows;           // tasks to finish (store rows), in dispatch order
  std::vector<std::int64_t> cost;  // by store row
  std::vector<int> bed_of_row;
  std::vector<char> bed_written;   // by bed index
  std::vector<int> blocks_of_row;  // blocks still to store, by row (0: whole or combine)
  int total = 0, done = 0, failed = 0;
  int split_tasks = 0, rods_done_before = 0;  // tasks in blocks; rods found stored
  std::int64_t total_cost = 0, done_cost = 0;
};

// Rods per block of a task: the sweep's run.rods_per_block when set; otherwise automatic:
// only when the workers outnumber the tasks to run, as many blocks as give every worker about
// kAutoBlocksPerWorker of them, none below kMinAutoRodsPerBlock rods (docs/sweep_format.md).
// 0: the task is not split. Dispatch only: the stored results do not depend on it.
int rods_per_block_of(int n_rods, int explicit_rpb, int workers, int tasks_to_run);

// Verifies every task of `table` in the store (and every rod of an unfinished one) and plans
// the units still to run: a task whole, its missing rods in blocks (rods_per_block_of), or its
// combine when every rod is stored; largest first. Tasks recorded as failed are planned again
// only with `retry_failed` (then from scratch).
Plan make_plan(store::StoreWriter& w, const TaskTable& table, bool retry_failed, int workers,
               int rods_per_block);

}  // namespace rodperc::campaign
