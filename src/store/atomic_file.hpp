#pragma once
// Output that appears complete or not at all: write to `<final>.tmp-XXXXXX` in the same
// directory, then commit() renames it over `final`. Destroying an uncommitted TempPath removes
// the temporary file, so a failure leaves nothing at `final` (and an older file there intact).
// A killed process cannot clean up: its `<final>.tmp-XXXXXX` is removed by the next TempPath
// for the same `final` (each live TempPath holds a lock on its file, a dead one's is free).
#include <string>

namespace rodperc::store {

class TempPath {
 public:
  // InputError when `final` is a directory or another non-regular file (a device such as
  // /dev/stdout, a pipe), or its directory does not exist or is not writable. A symbolic link
  // to a regular file: the file it points to is replaced.
  explicit TempPath(std::string final_path);
  ~TempPath();
  TempPath(const TempPath&) = delete;
  TempPath& operator=(const TempPath&) = delete;
  const std::string& path() const { return tmp_; }
  const std::string& final_path() const { return final_; }
  void commit();  // RuntimeFailure when the rename fails

 private:
  std::string final_, tmp_;
  int fd_ = -1;  // holds the liveness lock on tmp_
  bool done_ = false;
};

}  // namespace rodperc::store
