#pragma once
// What the master's dispatch cost, measured by master_loop (loops.hpp) and printed at the end
// of a campaign.
#include <cstdint>

namespace rodperc::campaign {

// What the master's dispatch cost (bench/master_ceiling.sh reads it): assignments handed out,
// the loop's wall time and the master process's CPU time in it (Open MPI's threads included).
// The second half of the assignments is timed apart: by then every worker holds its bed, so
// that rate is the steady one. Then the units by kind and how many workers got any.
struct DispatchStats {
  std::int64_t assignments = 0, messages = 0;
  double wall_s = 0, cpu_s = 0;
  std::int64_t half_assignments = 0;
  double half_wall_s = 0, half_cpu_s = 0;
  std::int64_t wholes = 0, blocks = 0, combines = 0;
  int workers = 0, busy_workers = 0;
  std::int64_t min_units = 0, max_units = 0;
};

// CPU time of this process (every thread) [s].
double process_cpu_s();

// The lines `rodperc sweep` prints on stderr at the end of a campaign of several ranks (none
// when the master handed nothing out).
void print_dispatch_stats(const DispatchStats& ds);

}  // namespace rodperc::campaign
