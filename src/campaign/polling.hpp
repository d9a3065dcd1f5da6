#pragma once
// Waiting without burning a core. Open MPI's blocking calls busy-poll; a master that waits
// for workers for hours, or a worker waiting at the end of a campaign for the others to
// finish, would keep a core at 100%. These helpers poll with MPI_Test and sleep in between,
// backing off from 0.2 ms to 20 ms (latency stays far below a task's duration).
#include <mpi.h>

#include <functional>

namespace rodperc::campaign {

// Waits for `req`; calls `idle` (may be empty) between polls, about every 20 ms at most.
void wait_sleeping(MPI_Request* req, MPI_Status* status, const std::function<void()>& idle = {});

// A barrier that sleeps while it waits.
void barrier_sleeping(MPI_Comm comm);

}  // namespace rodperc::campaign
