#pragma once
// The clean stop of a campaign: a signal asks the master to stop handing out units.
#include <atomic>

namespace rodperc::campaign {

// Set by SIGUSR1/SIGUSR2/SIGTERM handlers: the master stops handing out tasks, lets running ones
// finish, and the run returns with pending > 0.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

}  // namespace rodperc::campaign
