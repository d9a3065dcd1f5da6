#pragma once
// Disk space for the store: checked before anything is written, and reserved at creation, so
// that a full disk is a clear refusal up front and never a write error in the middle of a
// campaign (the store's metadata never changes after creation, so its data writes land in
// blocks that already exist).
#include <cstdint>
#include <string>

namespace rodperc::store {

// "4.7 GB (4,700,000,000 bytes)"-style text for messages.
std::string human_bytes(std::uint64_t bytes);

// What a file at `path` can still grow by: the free space of its file system for this user
// (statvfs f_bavail) and the process's file size limit (ulimit -f, RLIMIT_FSIZE).
struct SpaceAt {
  std::string dir;                        // the directory that was measured
  std::uint64_t free_bytes = 0;           // UINT64_MAX when statvfs failed
  std::uint64_t file_limit = UINT64_MAX;  // RLIMIT_FSIZE (UINT64_MAX: unlimited)
};
SpaceAt space_at(const std::string& path);

// RuntimeFailure when `bytes` more (a file that will reach `final_size` bytes) do not fit at
// `path`: "<what> needs N; <dir> has M free". Used before creating anything.
void require_space(const std::string& path, std::uint64_t bytes, std::uint64_t final_size,
                   const std::string& what);

// Allocates the blocks of [0, size) of an existing file (posix_fallocate: holes get real
// blocks, contents unchanged). RuntimeFailure naming the size when the disk (or the file size
// limit) is too small. Where the file system cannot allocate (EOPNOTSUPP), nothing is reserved
// and the statvfs check made before creation is all there is; returns false then.
bool reserve_file(const std::string& path, std::uint64_t size, const std::string& what);

// Allocates `bytes` past the end of an open file without changing its size
// (fallocate FALLOC_FL_KEEP_SIZE), for appends such as a new /index; false where unsupported.
bool reserve_past_end(const std::string& path, std::uint64_t bytes, const std::string& what);

}  // namespace rodperc::store
