#include "campaign/dispatch_stats.hpp"

#include <time.h>

#include <cstdio>

namespace rodperc::campaign {

double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void print_dispatch_stats(const DispatchStats& ds) {
  if (ds.assignments == 0) return;
  std::fprintf(
      stderr,
      "rodperc sweep: master: %lld assignments, %lld messages in %.3f s (%.3g assignments/s, "
      "as fast as the workers finish them), %.3f s CPU (%.3g us per assignment, the "
      "polling of an idle master included)\n",
      static_cast<long long>(ds.assignments), static_cast<long long>(ds.messages), ds.wall_s,
      static_cast<double>(ds.assignments) / ds.wall_s, ds.cpu_s,
      ds.cpu_s / static_cast<double>(ds.assignments) * 1e6);
  std::fprintf(stderr,
               "rodperc sweep: master: units %lld whole, %lld blocks, %lld combines; workers "
               "busy %d of %d (units per worker %lld to %lld)\n",
               static_cast<long long>(ds.wholes), static_cast<long long>(ds.blocks),
               static_cast<long long>(ds.combines), ds.busy_workers, ds.workers,
               static_cast<long long>(ds.min_units), static_cast<long long>(ds.max_units));
  if (ds.half_assignments > 0)
    std::fprintf(
        stderr,
        "rodperc sweep: master, second half: %lld assignments in %.3f s (%.3g assignments/s), "
        "%.3f s CPU (%.3g us per assignment)\n",
        static_cast<long long>(ds.half_assignments), ds.half_wall_s,
        static_cast<double>(ds.half_assignments) / ds.half_wall_s, ds.half_cpu_s,
        ds.half_cpu_s / static_cast<double>(ds.half_assignments) * 1e6);
}

}  // namespace rodperc::campaign
