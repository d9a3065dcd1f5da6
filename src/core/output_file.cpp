#include "core/output_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <random>

#include "core/error.hpp"

namespace rodperc {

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

std::string errno_text() { return std::strerror(errno); }

// (directory, last component) of `path`, the directory as given ("." when there is none).
std::pair<std::string, std::string> split_path(const std::string& path) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const std::size_t slash = p.rfind('/');
  if (slash == std::string::npos) return {".", p};
  return {slash == 0 ? "/" : p.substr(0, slash), p.substr(slash + 1)};
}

// `who` names the path in messages ("run: --out 'x.h5'").
std::string canonical_dir(const std::string& dir, const std::string& who) {
  char* real = ::realpath(dir.c_str(), nullptr);
  if (!real)
    throw InputError(who + ": directory '" + dir + "' does not exist or is not readable (" +
                     errno_text() + ")");
  std::string out(real);
  std::free(real);
  struct stat st {};
  if (::stat(out.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(who + ": '" + dir + "' is not a directory");
  return out;
}

std::string join(const std::string& dir, const std::string& name) {
  return dir == "/" ? "/" + name : dir + "/" + name;
}

// Removes `<name>.tmp-XXXXXX` files of `dir` whose writer is gone: a live OutputFile holds a
// lock on its file, so one that can be locked here belongs to nobody.
void remove_dead_siblings(int dirfd, const std::string& name) {
  const std::string prefix = name + ".tmp-";
  const int dup = ::dup(dirfd);
  if (dup < 0) return;
  DIR* d = ::fdopendir(dup);
  if (!d) {
    ::close(dup);
    return;
  }
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() != prefix.size() + 6 || n.compare(0, prefix.size(), prefix) != 0) continue;
    const int fd = ::openat(dirfd, n.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) continue;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && lock_whole(fd))
      ::unlinkat(dirfd, n.c_str(), 0);
    ::close(fd);
  }
  ::closedir(d);
}

}  // namespace

std::string canonical_path(const std::string& path) {
  if (path.empty()) throw InputError("the path is empty");
  if (char* real = ::realpath(path.c_str(), nullptr)) {
    std::string out(real);
    std::free(real);
    return out;
  }
  const auto [dir, name] = split_path(path);
  return join(canonical_dir(dir, "'" + path + "'"), name);
}

bool has_hdf5_signature(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  static const unsigned char want[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  bool found = false;
  // The signature sits at 0 or after a user block of 512, 1024, 2048, ... bytes.
  for (off_t at = 0; !found && at <= (off_t{1} << 30); at = at ? at * 2 : 512) {
    unsigned char sig[8] = {};
    if (::pread(fd, sig, 8, at) != 8) break;
    found = std::memcmp(sig, want, 8) == 0;
  }
  ::close(fd);
  return found;
}

OutputFile::OutputFile(OutputRequest request) : req_(std::move(request)) {
  const std::string& shown = req_.path;
  const std::string who = (req_.command.empty() ? std::string("rodperc") : req_.command) + ": " +
                          (req_.flag.empty() ? std::string() : req_.flag + " ") + "'" + shown + "'";
  if (shown.empty()) throw InputError(who + ": the output path is empty");
  auto [dir, name] = split_path(shown);
  if (name.empty() || name == "." || name == "..")
    throw InputError(who + " is a directory, not a file");
  dir_ = canonical_dir(dir, who);
  name_ = name;
  final_ = join(dir_, name_);
  // /proc/self/fd/N, /dev/stdout and the like: renaming onto them would replace a descriptor's
  // file or a device node; they are never outputs.
  if (final_.rfind("/proc/", 0) == 0 || final_.rfind("/dev/", 0) == 0)
    throw InputError(who + " is not a regular file");

  struct stat st {};
  if (::lstat(final_.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode))
      throw InputError(who +
                       " is a symbolic link: rodperc never writes through or over one (give "
                       "the real path, or remove the link)");
    if (S_ISDIR(st.st_mode)) throw InputError(who + " is a directory, not a file");
    if (!S_ISREG(st.st_mode))
      throw InputError(who + " is not a regular file (a device, pipe or socket)");
    for (const std::string& in : req_.inputs) {
      struct stat is {};
      if (!in.empty() && ::stat(in.c_str(), &is) == 0 && is.st_dev == st.st_dev &&
          is.st_ino == st.st_ino)
        throw InputError(who + " is the input '" + in + "' of " + req_.command +
                         ": an output never replaces its command's input, not even with --force");
    }
    if (has_hdf5_signature(final_)) {
      if (!req_.hdf5_refusal)
        throw InputError(
            who + " is an HDF5 file (a rodperc store, a bed file or another): " + req_.command +
            " never replaces one with this output, not even with "
            "--force (choose another path)");
      const std::string why = req_.hdf5_refusal(final_);
      if (!why.empty()) throw InputError(who + " " + why);
    }
    if (!req_.force)
      throw InputError(who + " exists: pass --force to replace it, or choose another path");
    existing_ = true;
    dev_ = st.st_dev;
    ino_ = st.st_ino;
    ctime_ns_ = static_cast<long long>(st.st_ctim.tv_sec) * 1000000000LL + st.st_ctim.tv_nsec;
  } else if (errno != ENOENT) {
    throw InputError(who + ": cannot inspect it (" + errno_text() + ")");
  }

  const int dirfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dirfd < 0) throw InputError(who + ": cannot open directory '" + dir_ + "': " + errno_text());
  remove_dead_siblings(dirfd, name_);
  static const char kAlnum[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::random_device rd;
  std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<std::uint64_t>(::getpid()));
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    std::string suffix(6, 'x');
    for (char& c : suffix) c = kAlnum[gen() % (sizeof kAlnum - 1)];
    const std::string tmp_name = name_ + ".tmp-" + suffix;
    const int fd =
        ::openat(dirfd, tmp_name.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd >= 0) {
      fd_ = fd;
      tmp_ = join(dir_, tmp_name);
    } else if (errno != EEXIST) {
      const std::string why = errno_text();
      ::close(dirfd);
      throw InputError(who + ": cannot write in '" + dir_ + "' (" + why + ")");
    }
  }
  ::close(dirfd);
  if (fd_ < 0) throw InputError(who + ": cannot create a temporary file in '" + dir_ + "'");
  // Held while this process lives: the mark by which a later run tells a live temporary file
  // from one left by a killed process.
  (void)lock_whole(fd_);
}

OutputFile::~OutputFile() {
  if (!done_ && !tmp_.empty()) ::unlink(tmp_.c_str());
  if (fd_ >= 0) ::close(fd_);
}

void OutputFile::write(std::string_view text) {
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::pwrite(fd_, text.data() + off, text.size() - off, static_cast<off_t>(off));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw RuntimeFailure("cannot write '" + req_.path + "' (temporary '" + tmp_ +
                           "'): " + (n < 0 ? errno_text() : std::string("short write")));
    off += static_cast<std::size_t>(n);
  }
  if (::ftruncate(fd_, static_cast<off_t>(text.size())) != 0)
    throw RuntimeFailure("cannot write '" + req_.path + "': " + errno_text());
}

void OutputFile::commit() {
  const std::string who =
      (req_.command.empty() ? std::string("rodperc") : req_.command) + ": '" + req_.path + "'";
  if (::fsync(fd_) != 0)
    throw RuntimeFailure("cannot write '" + req_.path + "' (temporary '" + tmp_ +
                         "'): " + errno_text());
  // The temporary file is 0600 (it may hold half an output); give it what a plain create would.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  (void)::fchmod(fd_, 0666 & ~mask);
  const int dirfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dirfd < 0) throw RuntimeFailure(who + ": cannot open directory '" + dir_ + "'");
  const std::string tmp_name = tmp_.substr(dir_.size() + (dir_ == "/" ? 0 : 1));
  int rc = 0;
  if (!existing_) {
    // Nothing was there when the command started: whatever appeared since is someone else's.
    rc = ::renameat2(dirfd, tmp_name.c_str(), dirfd, name_.c_str(), RENAME_NOREPLACE);
    if (rc != 0 && errno == EINVAL) {
      // A file system without RENAME_NOREPLACE: link() refuses an existing name as well.
      rc = ::linkat(dirfd, tmp_name.c_str(), dirfd, name_.c_str(), 0);
      if (rc == 0) ::unlinkat(dirfd, tmp_name.c_str(), 0);
    }
    if (rc != 0 && errno == EEXIST) {
      ::close(dirfd);
      throw InputError(who + " appeared while " + req_.command +
                       " was writing it: not replaced (pass --force, or choose another path)");
    }
  } else {
    struct stat st {};
    if (::fstatat(dirfd, name_.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 &&
        (st.st_dev != dev_ || st.st_ino != ino_ ||
         static_cast<long long>(st.st_ctim.tv_sec) * 1000000000LL + st.st_ctim.tv_nsec !=
             ctime_ns_)) {
      ::close(dirfd);
      throw InputError(who + " was replaced by another file while " + req_.command +
                       " was writing: not replaced (run it again)");
    }
    // rename never follows a link at the destination: it replaces the directory entry.
    rc = ::renameat(dirfd, tmp_name.c_str(), dirfd, name_.c_str());
  }
  if (rc != 0) {
    const std::string why = errno_text();
    ::close(dirfd);
    throw RuntimeFailure("cannot rename '" + tmp_ + "' to '" + final_ + "': " + why);
  }
  done_ = true;
  (void)::fsync(dirfd);
  ::close(dirfd);
}

void write_output_text(const OutputRequest& request, std::string_view text) {
  OutputFile out(request);
  out.write(text);
  out.commit();
}

}  // namespace rodperc
