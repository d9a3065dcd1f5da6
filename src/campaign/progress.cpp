#include "campaign/progress.hpp"

#include <cstdio>

namespace rodperc::campaign {

Progress::Progress(int total, std::int64_t total_cost, int already_done, std::int64_t done_cost,
                   double interval_s, bool tty)
    : total_(total),
      skipped_done_(already_done),
      total_cost_(total_cost),
      cost_skipped_(done_cost),
      interval_s_(interval_s),
      tty_(tty),
      t0_(Clock::now()),
      last_(t0_) {}

void Progress::started() { ++running_; }

void Progress::finished(bool failed, std::int64_t cost, std::int64_t trapped) {
  --running_;
  (failed ? failed_ : done_)++;
  cost_done_ += cost;
  trapped_ += trapped;
}

std::string Progress::line() const {
  const double el = std::chrono::duration<double>(Clock::now() - t0_).count();
  const int finished = done_ + failed_;
  const double per_hour = el > 0 ? finished / el * 3600.0 : 0.0;
  const std::int64_t left_cost = total_cost_ - cost_skipped_ - cost_done_;
  char eta[32] = "--:--:--";
  if (cost_done_ > 0 && el > 0) {
    const long s =
        static_cast<long>(static_cast<double>(left_cost) / (static_cast<double>(cost_done_) / el));
    std::snprintf(eta, sizeof eta, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  }
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "tasks %d/%d done, %d running, %d failed | %lld rods trapped | %.1f tasks/h | ETA %s",
      done_ + skipped_done_, total_, running_, failed_, static_cast<long long>(trapped_), per_hour,
      eta);
  return buf;
}

void Progress::tick() {
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (tty_) {
    if (since < 0.5) return;
    const int width = 30;
    const int fill = total_ ? (done_ + failed_ + skipped_done_) * width / total_ : width;
    std::fprintf(stderr, "\r[%-*s] %s", width,
                 std::string(static_cast<std::size_t>(fill), '#').c_str(), line().c_str());
  } else {
    if (since < interval_s_) return;
    std::fprintf(stderr, "rodperc sweep: %s\n", line().c_str());
  }
  std::fflush(stderr);
  last_ = now;
}

void Progress::final_line() {
  std::fprintf(stderr, "%srodperc sweep: %s\n", tty_ ? "\n" : "", line().c_str());
  std::fflush(stderr);
}

}  // namespace rodperc::campaign
