#pragma once
// `rodperc index`: the derived results of a store (docs/index.md) into its /index group or a
// file of their own, optionally as CSV files; serial, after the sweep, re-runnable.
#include <string>

#include "index/campaign_index.hpp"

namespace rodperc::app {

struct IndexRequest {
  std::string store_path;
  index::IndexParams params;
  std::string out_path;  // "": into the store's /index; else a new HDF5 file of its own
  std::string csv_dir;   // "": no CSV; else every table as CSV in this folder (created)
  bool force = false;    // replace an existing out_path or earlier CSV files
  bool partial = false;  // index the finished tasks of a store that has unfinished ones
};

struct IndexOutcome {
  index::StoreIndex index;
  int pending = 0, corrupt = 0, failed = 0;  // tasks left out, by state
};

// Every output is checked before anything is computed (a store a sweep holds is refused unless
// out_path is given); the store is closed before /index is written. InputError when tasks are
// unfinished and not `partial`, or when no task is finished.
IndexOutcome index_store(const IndexRequest& req);

}  // namespace rodperc::app
