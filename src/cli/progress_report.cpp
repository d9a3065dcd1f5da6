#include "cli/progress_report.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "core/error.hpp"
#include "core/output_file.hpp"

namespace rodperc::cli {

ProgressReport::ProgressReport(std::string prefix, bool quiet, const std::string& log_path)
    : prefix_(std::move(prefix)), quiet_(quiet), tty_(::isatty(STDERR_FILENO) == 1) {
  if (const char* e = std::getenv("RODPERC_PROGRESS_INTERVAL_S")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && v >= 0) line_interval_s_ = v;
  }
  interval_s_ = tty_ ? 0.5 : line_interval_s_;
  last_ = last_log_ = Clock::now() - std::chrono::hours(1);
  if (log_path.empty()) return;
  const int fd =
      ::open(log_path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0)
    throw InputError(prefix_ + ": --log '" + log_path + "': " +
                     (errno == ELOOP ? std::string("is a symbolic link: rodperc never writes "
                                                   "through one")
                                     : std::string(std::strerror(errno))));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || has_hdf5_signature(log_path)) {
    ::close(fd);
    throw InputError(prefix_ + ": --log '" + log_path +
                     "' is not a log (a regular text file): never written into a store");
  }
  log_ = ::fdopen(fd, "a");
  if (!log_) {
    ::close(fd);
    throw InputError(prefix_ + ": --log '" + log_path + "': cannot open it");
  }
}

ProgressReport::~ProgressReport() {
  if (open_line_ && !quiet_) std::fputc('\n', stderr);
  if (log_) std::fclose(log_);
}

void ProgressReport::to_log(const std::string& text) {
  if (!log_) return;
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S UTC", &tm);
  std::fprintf(log_, "%s %s: %s\n", stamp, prefix_.c_str(), text.c_str());
  std::fflush(log_);
}

void ProgressReport::update(const std::string& text) {
  const auto now = Clock::now();
  // The log keeps the batch cadence even when a terminal gets the fast one.
  if (std::chrono::duration<double>(now - last_log_).count() >= line_interval_s_) {
    last_log_ = now;
    to_log(text);
  }
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  if (!quiet_) {
    if (tty_) {
      std::fprintf(stderr, "\r%s: %s   ", prefix_.c_str(), text.c_str());
      open_line_ = true;
    } else {
      std::fprintf(stderr, "%s: %s\n", prefix_.c_str(), text.c_str());
    }
    std::fflush(stderr);
  }
}

void ProgressReport::line(const std::string& text) {
  if (!quiet_) {
    if (open_line_) std::fputc('\n', stderr);
    open_line_ = false;
    std::fprintf(stderr, "%s: %s\n", prefix_.c_str(), text.c_str());
    std::fflush(stderr);
  }
  to_log(text);
}

}  // namespace rodperc::cli
