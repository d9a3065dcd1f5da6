#pragma once
// `rodperc status`: every task of a store verified and counted per (R, L*), also while a sweep
// writes it; optionally the tasks not done written as a manifest for resubmission.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/output_file.hpp"
#include "store/layout.hpp"

namespace rodperc::app {

struct StateCounts {
  int done = 0, pending = 0, failed = 0, corrupt = 0;
};

// One task as status lists it.
struct TaskStatusRow {
  std::string id;
  double R = 0, Lstar = 0;
  int n = 0;
  std::uint64_t seed = 0;
  store::TaskStatus status;
  std::int32_t attempts = 0;
  int rods = 0, rods_stored = 0;  // rods_stored: verified rods (all of a done task, 0 failed)
};

struct StoreStatus {
  std::string kind, code_version;
  std::vector<TaskStatusRow> tasks;                         // in store order
  std::map<std::pair<double, double>, StateCounts> groups;  // by (R, Lstar_key)
  StateCounts all;
  // Tasks in blocks (docs/store_layout.md): unfinished tasks with some rods stored already.
  int partial = 0;
  std::int64_t partial_rods = 0, partial_stored = 0;
  std::size_t manifest_tasks = 0;  // tasks written to the pending manifest
};

// Verifies every task (and every rod of an unfinished one) of the store at `path`. With
// `pending_manifest` (checked by the caller before the store is read), the tasks not done are
// written to it as a manifest of the store's sweep: InputError for a store that records no
// sweep, RuntimeFailure for a task not in it.
StoreStatus store_status(const std::string& path, OutputFile* pending_manifest = nullptr);

}  // namespace rodperc::app
