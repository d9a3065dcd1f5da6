#pragma once
// Progress of long work (bed building, runs, pore networks) on stderr: on a terminal a line
// rewritten in place twice a second; elsewhere (a batch job's log) a new line at most every 30 s
// (RODPERC_PROGRESS_INTERVAL_S overrides it, for tests); with --log FILE every line also goes to
// FILE with a UTC time stamp, appended (a log is the one output that grows in place: opened
// without following a link, never an HDF5 file).
#include <chrono>
#include <cstdio>
#include <string>

namespace rodperc::cli {

class ProgressReport {
 public:
  // `prefix` starts every line ("rodperc run"); `quiet` silences stderr (not the log).
  // InputError when `log_path` is a link, not a regular file, or an HDF5 file.
  ProgressReport(std::string prefix, bool quiet, const std::string& log_path);
  ~ProgressReport();
  ProgressReport(const ProgressReport&) = delete;
  ProgressReport& operator=(const ProgressReport&) = delete;
  // Rate-limited as above.
  void update(const std::string& text);
  // Always written (ends a terminal's rewritten line first).
  void line(const std::string& text);

 private:
  using Clock = std::chrono::steady_clock;
  void to_log(const std::string& text);
  std::string prefix_;
  bool quiet_ = false, tty_ = false, open_line_ = false;
  double line_interval_s_ = 30, interval_s_ = 30;
  Clock::time_point last_, last_log_;
  std::FILE* log_ = nullptr;
};

}  // namespace rodperc::cli
