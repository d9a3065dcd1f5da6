#include "campaign/execute_task.hpp"

#include <chrono>
#include <exception>

namespace rodperc::campaign {

Execution execute_task(store::StoreWriter& w, int row, const Bed& bed, const TaskInput& input,
                       int rank, const RodProgress& progress) {
  w.begin_task(row);
  Execution ex;
  try {
    ex.result = run_task(bed, input, 0, -1, progress);
    if (ex.result.status != "done")
      ex.failure = ex.result.failure_reason.empty() ? "failed" : ex.result.failure_reason;
  } catch (const std::exception& e) {
    ex.failure = e.what();
  }
  // A failed task keeps no data (its partial rods would mix with finished ones in every
  // reader): the status and the reason only.
  if (ex.failure.empty()) {
    w.write_task(row, ex.result, rank);
    ex.done = true;
  } else {
    w.mark_failed(row, ex.failure, rank);
  }
  return ex;
}

Execution execute_block(store::StoreWriter& w, int row, const Bed& bed, const TaskInput& input,
                        int rod_begin, int rod_end, int rank) {
  Execution ex;
  try {
    ex.result = run_task(bed, input, rod_begin, rod_end);
    if (ex.result.status != "done")
      ex.failure = ex.result.failure_reason.empty() ? "failed" : ex.result.failure_reason;
  } catch (const std::exception& e) {
    ex.failure = e.what();
  }
  if (ex.failure.empty()) {
    w.write_rods(row, rod_begin, ex.result, rank);
    ex.done = true;
  }
  return ex;
}

Execution combine_task(store::StoreWriter& w, int row, int rank, double blocks_wall_s,
                       std::int32_t blocks_dem_lanes) {
  const auto t0 = std::chrono::steady_clock::now();
  w.begin_task(row);
  Execution ex;
  ex.result = w.read_rods(row);
  combine_rods(ex.result, ex.result.geometry.dt_T);
  ex.result.status = "done";
  // Not hashed: the blocks' time the master summed, and the combine's; their DEM path.
  ex.result.dem_lanes = blocks_dem_lanes;
  ex.result.wall_s =
      blocks_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.write_task_rows(row, ex.result, rank);
  ex.done = true;
  return ex;
}

}  // namespace rodperc::campaign
