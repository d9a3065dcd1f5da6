#include "store/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/error.hpp"

namespace rodperc::store {

namespace {

#ifdef F_OFD_SETLK
constexpr int kSetLk = F_OFD_SETLK;
#else
constexpr int kSetLk = F_SETLK;
#endif

bool lock_whole(int fd) {
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  return ::fcntl(fd, kSetLk, &fl) == 0;
}

// Removes `<final>.tmp-XXXXXX` files whose writer is gone: a live TempPath holds a lock on its
// file, so one that can be locked here belongs to nobody.
void remove_dead_siblings(const std::string& final_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path fp(final_path);
  const std::string prefix = fp.filename().string() + ".tmp-";
  const fs::path dir = fp.has_parent_path() ? fp.parent_path() : fs::path(".");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) continue;
    if (!e.is_regular_file(ec)) continue;
    const int fd = ::open(e.path().c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) continue;
    if (lock_whole(fd)) ::unlink(e.path().c_str());
    ::close(fd);
  }
}

}  // namespace

TempPath::TempPath(std::string final_path) : final_(std::move(final_path)) {
  if (final_.empty()) throw InputError("the output path is empty");
  // /dev/stdout and friends are links to /proc/self/fd/N: renaming onto them would replace
  // the file behind a descriptor (or a device node), not write to it.
  {
    std::string p = final_;
    for (int hop = 0; hop < 40; ++hop) {
      if (p.rfind("/dev/", 0) == 0 || p.rfind("/proc/", 0) == 0)
        throw InputError("output '" + final_ + "' is not a regular file");
      char buf[4096];
      const ssize_t n = readlink(p.c_str(), buf, sizeof buf - 1);
      if (n <= 0) break;
      std::string target(buf, static_cast<std::size_t>(n));
      if (target[0] != '/') {
        const std::size_t slash = p.rfind('/');
        target = (slash == std::string::npos ? std::string() : p.substr(0, slash + 1)) + target;
      }
      p = target;
    }
  }
  struct stat st {};
  if (stat(final_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw InputError("output '" + final_ + "' is a directory");
    // Renaming onto a device, a pipe or a terminal (/dev/stdout) would replace it: refuse.
    if (!S_ISREG(st.st_mode)) throw InputError("output '" + final_ + "' is not a regular file");
    struct stat lst {};
    if (lstat(final_.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
      // Replace the file the link points to, not the link.
      char* real = realpath(final_.c_str(), nullptr);
      if (real) {
        final_ = real;
        std::free(real);
      }
    }
  }
  remove_dead_siblings(final_);
  std::vector<char> templ(final_.begin(), final_.end());
  for (char c : std::string(".tmp-XXXXXX")) templ.push_back(c);
  templ.push_back('\0');
  const int fd = mkstemp(templ.data());
  if (fd < 0) throw InputError("cannot write output '" + final_ + "': " + std::strerror(errno));
  tmp_ = templ.data();
  // Held while this process lives: the mark by which a later run tells a live temporary file
  // from one left by a killed process (SIGKILL, SIGXFSZ before it was ignored, a node crash).
  if (lock_whole(fd))
    fd_ = fd;
  else
    ::close(fd);
}

TempPath::~TempPath() {
  if (!done_ && !tmp_.empty()) std::remove(tmp_.c_str());
  if (fd_ >= 0) ::close(fd_);
}

void TempPath::commit() {
  // mkstemp makes the file 0600: give it the permissions a plain create would.
  const mode_t mask = umask(0);
  umask(mask);
  chmod(tmp_.c_str(), 0666 & ~mask);
  if (std::rename(tmp_.c_str(), final_.c_str()) != 0)
    throw RuntimeFailure("cannot rename '" + tmp_ + "' to '" + final_ +
                         "': " + std::strerror(errno));
  done_ = true;
}

}  // namespace rodperc::store
