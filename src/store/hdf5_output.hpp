#pragma once
// HDF5 outputs (a single-task store, a bed file, an index file) go through the one output gate
// (core/output_file.hpp) with the store's own rule for an existing HDF5 file: a campaign store
// of any format version is never replaced, not even with --force (nothing a single command
// writes stands in for a campaign's results), nor an HDF5 file rodperc cannot read (it may be
// a damaged store). Any other existing file is replaced with --force, under its writer lock
// (store_lock.hpp) until the new file is in place, so no other writer is in the middle of it.
#include <string>

#include "core/output_file.hpp"
#include "store/store_lock.hpp"

namespace rodperc::store {

// "" when the HDF5 file at `path` may be replaced with --force, else why it never may.
std::string hdf5_output_refusal(const std::string& path);

class Hdf5Output {
 public:
  // InputError as OutputFile; RuntimeFailure (exit 1) when the file to replace is being
  // written by another rodperc.
  explicit Hdf5Output(OutputRequest request);
  const std::string& path() const { return file_.path(); }  // write here
  const std::string& final_path() const { return file_.final_path(); }
  void commit() { file_.commit(); }

 private:
  std::string command_;
  OutputFile file_;
  StoreLock lock_;
};

}  // namespace rodperc::store
