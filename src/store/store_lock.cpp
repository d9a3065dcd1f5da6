#include "store/store_lock.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "core/error.hpp"
#include "core/output_file.hpp"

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
    store_fd_ = o.store_fd_;
    o.fd_ = -1;
    o.store_fd_ = -1;
  }
  return *this;
}

void StoreLock::release() {
  // Closing a descriptor releases its record lock; the record stays (stale, harmless).
  if (store_fd_ >= 0) ::close(store_fd_);
  store_fd_ = -1;
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
}

std::string StoreLock::lock_path(const std::string& store_path) {
  return canonical_path(store_path) + ".lock";
}

void StoreLock::attach(const std::string& store_path) {
  if (fd_ < 0 || store_fd_ >= 0) return;
  const std::string real = canonical_path(store_path);
  const int fd = ::open(real.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
  // A store this process cannot open for writing cannot be written through this name either:
  // the writer fails on its own, with HDF5's message.
  if (fd < 0) return;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return;
  }
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  fl.l_start = static_cast<off_t>(kStoreByteLocked);
  fl.l_len = 1;
  if (::fcntl(fd, kSetLk, &fl) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EACCES || e == EAGAIN)
      throw RuntimeFailure("store '" + store_path +
                           "' is being written by another rodperc through another name of the "
                           "same file (a hard link): one writer at a time (wait for it to end)");
    throw RuntimeFailure("cannot lock store '" + store_path + "': " + std::strerror(e) +
                         " (the file system must support fcntl locks; on Lustre mount with "
                         "-o flock)");
  }
  store_fd_ = fd;
}

StoreLock StoreLock::acquire(const std::string& store_path, const std::string& command) {
  const std::string lp = lock_path(store_path);
  const int fd = ::open(lp.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0 && errno == ELOOP)
    throw InputError("the lock file '" + lp + "' of store '" + store_path +
                     "' is a symbolic link: rodperc never follows one (remove the link)");
  if (fd < 0)
    throw RuntimeFailure("cannot create the lock file '" + lp + "' of store '" + store_path +
                         "': " + std::strerror(errno) + " (a writer needs a writable directory)");
  {
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InputError("the lock file '" + lp + "' of store '" + store_path +
                       "' is not a regular file (remove it)");
    }
  }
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
  l.attach(store_path);  // a store that exists: its inode too
  return l;
}

std::string StoreLock::holder(const std::string& store_path) {
  std::string lp;
  try {
    lp = lock_path(store_path);
  } catch (const InputError&) {
    return "";
  }
  const int fd = ::open(lp.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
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
