#pragma once
// One task executed into a store: the one way `rodperc run` and a campaign worker run a task,
// so that the single-task store of `run` is literally the one-task campaign store.
#include <string>

#include "bed/bed.hpp"
#include "dem/percolation_run.hpp"
#include "dem/task.hpp"
#include "store/store.hpp"

namespace rodperc::campaign {

struct Execution {
  bool done = false;
  std::string failure;  // why the task failed (empty when done), as recorded in the store
  TaskResult result;    // the result when done (rods, trapped count, wall time)
};

// Runs the task of store row `row` on `bed` and records it: attempts += 1, then either its
// results (done) or the failure with its reason and no data (a numerical failure of the run,
// or any exception from the computation). Only the computation can fail a task: an exception
// from a store write propagates (the row stays pending, the caller stops).
Execution execute_task(store::StoreWriter& w, int row, const Bed& bed, const TaskInput& input,
                       int rank = 0, const RodProgress& progress = {});

// A block of the task of row `row`: rods [rod_begin, rod_end) run and stored with their rods'
// checksums (StoreWriter::write_rods). done false (nothing written) when the run failed: the
// task is then run whole (execute_task), which records the failure the unsplit run has.
Execution execute_block(store::StoreWriter& w, int row, const Bed& bed, const TaskInput& input,
                        int rod_begin, int rod_end, int rank = 0);

// The task of row `row`, all of whose rods are stored: read back, combined in rod order
// (combine_rods) and its per-task rows and completion record written: the bytes of the
// unsplit run. RuntimeFailure when a rod is missing or does not verify.
// The stored wall_s is blocks_wall_s (the blocks' time, as the caller knows it) plus the
// combine's own; dem_lanes is blocks_dem_lanes (the most lanes of the blocks this campaign ran:
// 0 when all of them were stored by an earlier run).
Execution combine_task(store::StoreWriter& w, int row, int rank = 0, double blocks_wall_s = 0,
                       std::int32_t blocks_dem_lanes = 0);

}  // namespace rodperc::campaign
