#include "store/space.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace rodperc::store {

std::string human_bytes(std::uint64_t b) {
  char buf[64];
  const double x = static_cast<double>(b);
  if (x >= 1e12)
    std::snprintf(buf, sizeof buf, "%.1f TB", x / 1e12);
  else if (x >= 1e9)
    std::snprintf(buf, sizeof buf, "%.2f GB", x / 1e9);
  else if (x >= 1e6)
    std::snprintf(buf, sizeof buf, "%.1f MB", x / 1e6);
  else if (x >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1f kB", x / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(b));
  return std::string(buf) + " (" + std::to_string(b) + " bytes)";
}

SpaceAt space_at(const std::string& path) {
  SpaceAt s;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  s.dir = (fs::is_directory(p, ec) ? p : p.parent_path()).string();
  struct statvfs v {};
  if (const char* fake = std::getenv("RODPERC_TEST_FREE_BYTES"); fake && *fake) {
    // Test-only: a disk of this many free bytes, where no small file system can be mounted.
    s.free_bytes = std::strtoull(fake, nullptr, 10);
  } else if (statvfs(s.dir.c_str(), &v) == 0) {
    s.free_bytes = static_cast<std::uint64_t>(v.f_bavail) * static_cast<std::uint64_t>(v.f_frsize);
  } else {
    s.free_bytes = UINT64_MAX;
  }
  struct rlimit rl {};
  if (getrlimit(RLIMIT_FSIZE, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) s.file_limit = rl.rlim_cur;
  return s;
}

namespace {
// Test-only (tests/py/test_store_limits.py): RODPERC_TEST_NO_SPACE_CHECK=1 skips the checks and
// reservations, so that the tests can reach the write errors of a disk that fills up anyway.
bool checks_off() {
  static const bool off = [] {
    const char* v = std::getenv("RODPERC_TEST_NO_SPACE_CHECK");
    return v && *v == '1';
  }();
  return off;
}
}  // namespace

void require_space(const std::string& path, std::uint64_t bytes, std::uint64_t final_size,
                   const std::string& what) {
  if (checks_off()) return;
  const SpaceAt s = space_at(path);
  if (final_size > s.file_limit)
    throw RuntimeFailure(what + " needs a file of " + human_bytes(final_size) +
                         "; the file size limit (ulimit -f) is " + human_bytes(s.file_limit));
  if (s.free_bytes != UINT64_MAX && bytes > s.free_bytes)
    throw RuntimeFailure(what + " needs " + human_bytes(bytes) + " of disk; " + s.dir + " has " +
                         human_bytes(s.free_bytes) + " free");
}

bool reserve_file(const std::string& path, std::uint64_t size, const std::string& what) {
  if (checks_off()) return false;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0)
    throw RuntimeFailure("cannot open '" + path +
                         "' to reserve its space: " + std::strerror(errno));
  const int e = ::posix_fallocate(fd, 0, static_cast<off_t>(size));
  const int c = ::close(fd);
  if (e == 0 && c == 0) return true;
  if (e == EOPNOTSUPP || e == EINVAL) return false;
  const SpaceAt s = space_at(path);
  const int why = e ? e : errno;
  throw RuntimeFailure(what + " needs " + human_bytes(size) + " of disk at " + s.dir + " (" +
                       human_bytes(s.free_bytes) + " free): " + std::strerror(why));
}

bool reserve_past_end(const std::string& path, std::uint64_t bytes, const std::string& what) {
  if (checks_off()) return false;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw RuntimeFailure("cannot open '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw RuntimeFailure("cannot stat '" + path + "': " + std::strerror(errno));
  }
  int r = ::fallocate(fd, FALLOC_FL_KEEP_SIZE, st.st_size, static_cast<off_t>(bytes));
  const int e = r == 0 ? 0 : errno;
  ::close(fd);
  if (r == 0) return true;
  if (e == EOPNOTSUPP || e == ENOSYS || e == EINVAL) return false;
  const SpaceAt s = space_at(path);
  throw RuntimeFailure(what + " needs " + human_bytes(bytes) + " more disk at " + s.dir + " (" +
                       human_bytes(s.free_bytes) + " free): " + std::strerror(e) +
                       "; the store is unchanged");
}

}  // namespace rodperc::store
