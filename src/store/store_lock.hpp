#pragma once
// One writer per store. HDF5 allows a single writer, and its own file locking is off on the
// parallel file systems Slurm clusters use (HDF5_USE_FILE_LOCKING=FALSE, jobs/), so every
// rodperc writer (sweep, resume, index, run/bed --force onto an existing file) first takes an
// exclusive POSIX record lock (fcntl F_SETLK) on `<store>.lock`, a small file beside the
// store that holds the owner record "host pid since command". fcntl locks are the ones NFS
// (NLM / v4), Lustre (mounted with flock), GPFS and BeeGFS honour across nodes.
//
// After a crash: the lock belongs to the process, so the kernel (or the NFS lock manager when
// the client dies) releases it when the holder dies; the `.lock` file stays behind with a stale
// record, which is harmless: a later writer takes the lock and overwrites the record. Nothing
// ever needs to be deleted by hand. The file is never removed by rodperc (removing it while
// another process waits on it would let two writers lock two different files).
//
// The lock follows the file, not its name: the lock file is named from the store's canonical
// path (links followed, `..` resolved), so a symbolic link or another spelling of the path
// meets the same lock, and once the store exists its holder also takes an open-file-description
// lock on one byte of the store file itself, far past any data (kStoreByteLocked), so a hard
// link (another name of the same inode) meets it too. The lock file is opened without following
// a link and must be a regular file: a link planted at `<store>.lock` is refused, never written
// through.
//
// Readers (status, summary, export, index --out) take no lock: they open the store read-only.
#include <string>

namespace rodperc::store {

class StoreLock {
 public:
  StoreLock() = default;
  // Takes the lock of `store_path` for `command` (e.g. "sweep"). RuntimeFailure (exit 1) when
  // another process holds it, naming the holder: "store X is being written by rodperc sweep
  // (host h, pid p, since 2026-12-15 13:20:00 UTC)".
  static StoreLock acquire(const std::string& store_path, const std::string& command);
  // The owner record of a held lock ("" when nobody holds it).
  static std::string holder(const std::string& store_path);
  // `<canonical store path>.lock` (InputError when the store's directory does not exist).
  static std::string lock_path(const std::string& store_path);
  // Takes the lock on the store file itself, once a holder has created it (sweep: after the
  // rename into place). RuntimeFailure when another process holds it through another name.
  void attach(const std::string& store_path);
  // The byte of the store file the holder locks: past the end of any store (HDF5 never locks
  // and never writes there; MPI-IO's locks cover the bytes it writes).
  static constexpr long long kStoreByteLocked = 1LL << 62;

  StoreLock(StoreLock&& o) noexcept : fd_(o.fd_), store_fd_(o.store_fd_) {
    o.fd_ = -1;
    o.store_fd_ = -1;
  }
  StoreLock& operator=(StoreLock&& o) noexcept;
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;
  ~StoreLock() { release(); }
  void release();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  int store_fd_ = -1;  // the store file, holding kStoreByteLocked
};

}  // namespace rodperc::store
