#include "store/store_lock.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "core/error.hpp"

namespace rodperc::store {

namespace {

// Open-file-description locks (Linux 3.15+) belong to the descriptor, not the process, so an
// unrelated open/close of the lock file elsewhere in the process cannot drop the lock; the NFS
// client maps them to the same network locks as classic POSIX locks.
#ifdef F_OFD_SETLK
constexpr int kSetLk = F_OFD_SETLK;
constexpr int kGetLk = F_OFD_GETLK;
#else
constexpr int kSetLk = F_SETLK;
constexpr int kGetLk = F_GETLK;
#endif

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string read_record(int fd) {
  char buf[512];
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return "";
  std::string s(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
}

// "host H, pid P, since T, rodperc C" from the record "host\npid\nsince\ncommand".
std::string describe(const std::string& rec, pid_t lock_pid) {
  std::string f[4];
  std::size_t i = 0, a = 0;
  while (i < 4 && a <= rec.size()) {
    const std::size_t b = rec.find('\n', a);
    f[i++] = rec.substr(a, b == std::string::npos ? std::string::npos : b - a);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  if (f[0].empty()) {
    // The record is being written or unreadable (the kernel reports no pid for OFD locks).
    return lock_pid > 0 ? "rodperc (pid " + std::to_string(lock_pid) + ")" : "another rodperc";
  }
  return "rodperc " + (f[3].empty() ? std::string("?") : f[3]) + " (host " + f[0] + ", pid " +
         f[1] + ", since " + f[2] + ")";
}

}  // namespace

StoreLock& StoreLock::operator=(StoreLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void StoreLock::release() {
  if (fd_ < 0) return;
  // Closing the descriptor releases the record lock; the record stays (stale, harmless).
  ::close(fd_);
  fd_ = -1;
}

StoreLock StoreLock::acquire(const std::string& store_path, const std::string& command) {
  const std::string lp = lock_path(store_path);
  const int fd = ::open(lp.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0)
    throw RuntimeFailure("cannot create the lock file '" + lp + "' of store '" + store_path +
                         "': " + std::strerror(errno) + " (a writer needs a writable directory)");
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  fl.l_start = 0;
  fl.l_len = 0;  // the whole file
  if (::fcntl(fd, kSetLk, &fl) != 0) {
    const int e = errno;
    if (e == EACCES || e == EAGAIN) {
      struct flock q {};
      q.l_type = F_WRLCK;
      q.l_whence = SEEK_SET;
      pid_t pid = 0;
      if (::fcntl(fd, kGetLk, &q) == 0 && q.l_type != F_UNLCK) pid = q.l_pid;
      const std::string who = describe(read_record(fd), pid);
      ::close(fd);
      throw RuntimeFailure("store '" + store_path + "' is being written by " + who +
                           ": one writer at a time (wait for it to end; readers such as rodperc "
                           "status may run now)");
    }
    ::close(fd);
    throw RuntimeFailure(
        "cannot lock '" + lp + "': " + std::strerror(e) +
        " (the file system must support fcntl locks; on Lustre mount with -o flock)");
  }
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  const std::string rec = std::string(host) + "\n" + std::to_string(::getpid()) + "\n" + now_utc() +
                          "\n" + command + "\n";
  // Best effort: the lock, not the record, is what excludes other writers.
  if (::ftruncate(fd, 0) == 0) {
    const ssize_t w = ::pwrite(fd, rec.data(), rec.size(), 0);
    (void)w;
  }
  StoreLock l;
  l.fd_ = fd;
  return l;
}

std::string StoreLock::holder(const std::string& store_path) {
  const std::string lp = lock_path(store_path);
  const int fd = ::open(lp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  struct flock q {};
  q.l_type = F_RDLCK;
  q.l_whence = SEEK_SET;
  std::string out;
  if (::fcntl(fd, kGetLk, &q) == 0 && q.l_type != F_UNLCK) out = describe(read_record(fd), q.l_pid);
  ::close(fd);
  return out;
}

}  // namespace rodperc::store
