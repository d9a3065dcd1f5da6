#pragma once
// The three loops a campaign runs on its ranks: the master's (rank 0 of several), a worker's,
// and the serial loop of a one-rank campaign; each stops handing out units on a stop signal
// (stop_signal.hpp) or a store failure.
#include <mpi.h>

#include <string>

#include "campaign/dispatch_stats.hpp"
#include "campaign/options.hpp"
#include "campaign/progress.hpp"
#include "campaign/task_runner.hpp"
#include "campaign/work_plan.hpp"

namespace rodperc::campaign {

// Rank 0 of `size` ranks: hands out the plan's units on demand until every worker has been
// sent kStop; counts into `out` (pending: the tasks left unfinished) and `ds`.
void master_loop(MPI_Comm comm, int size, Plan& plan, Progress& progress, Outcome& out,
                 DispatchStats& ds);

// Returns the store failure that ended this worker's part ("" if none).
std::string worker_loop(MPI_Comm comm, TaskRunner& runner);

// One rank does everything in order; returns the store failure that stopped it ("" if none).
std::string serial_loop(TaskRunner& runner, Plan& plan, Progress& progress, Outcome& out);

}  // namespace rodperc::campaign
