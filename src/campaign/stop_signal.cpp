#include "campaign/stop_signal.hpp"

#include <csignal>

namespace rodperc::campaign {

std::atomic<bool> g_stop_requested{false};

namespace {

void on_stop_signal(int) { g_stop_requested.store(true); }

}  // namespace

void install_stop_handlers() {
  // mpirun (Open MPI 4.1) forwards SIGUSR1 and SIGUSR2 to every rank; SIGTERM to mpirun is
  // not forwarded but turned into a kill of the job (docs/campaigns.md, "Stopping a sweep"). srun
  // and scancel deliver SIGTERM to every rank, where it is a clean stop like SIGUSR1.
  std::signal(SIGUSR1, on_stop_signal);
  std::signal(SIGUSR2, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

}  // namespace rodperc::campaign
