#include "campaign/polling.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace rodperc::campaign {

void wait_sleeping(MPI_Request* req, MPI_Status* status, const std::function<void()>& idle) {
  auto pause = std::chrono::microseconds(200);
  for (;;) {
    int flag = 0;
    MPI_Test(req, &flag, status);
    if (flag) return;
    if (idle) idle();
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(20000));
  }
}

void barrier_sleeping(MPI_Comm comm) {
  MPI_Request req;
  MPI_Ibarrier(comm, &req);
  wait_sleeping(&req, MPI_STATUS_IGNORE);
}

}  // namespace rodperc::campaign
