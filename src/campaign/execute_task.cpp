#include "campaign/execute_task.hpp"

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

}  // namespace rodperc::campaign
