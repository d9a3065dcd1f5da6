#pragma once
// Progress of a campaign on stderr: tasks done / running / failed of total, rods trapped,
// tasks per hour, ETA (from the estimated cost of what is left). On a terminal a bar redrawn in
// place; otherwise one line per `interval_s` (default a minute) and a last line at the end.
#include <chrono>
#include <cstdint>
#include <string>

namespace rodperc::campaign {

class Progress {
 public:
  Progress(int total, std::int64_t total_cost, int already_done, std::int64_t done_cost,
           double interval_s, bool tty);
  void started();
  void finished(bool failed, std::int64_t cost, std::int64_t trapped);
  void tick();  // prints if due
  void final_line();
  std::string line() const;

 private:
  using Clock = std::chrono::steady_clock;
  int total_, done_ = 0, failed_ = 0, running_ = 0, skipped_done_;
  std::int64_t total_cost_, cost_done_ = 0, cost_skipped_, trapped_ = 0;
  double interval_s_;
  bool tty_;
  Clock::time_point t0_, last_;
};

}  // namespace rodperc::campaign
