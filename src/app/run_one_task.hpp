#pragma once
// `rodperc run`: one task into a single-task store (the 1-task case of the campaign layout),
// with the bed of a file or the bed its protocol builds stored in it.
#include <functional>
#include <optional>
#include <string>

#include "bed/bed_check.hpp"
#include "campaign/execute_task.hpp"
#include "core/units.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::app {

struct RunRequest {
  Task task;  // made from the options; its bed protocol builds the bed without bed_file
  // As given, not as the task canonicalises it (a -0 stays): the bed is built with it and the
  // store records it.
  Material material;
  // None: the bed of task.bed.protocol is built; else a bed file, a store or a text bed.
  std::optional<std::string> bed_file;
  std::string bed_id;      // which bed of a bed_file holding several ("": its only one)
  BedCheck bed_check;      // what the bed of bed_file must be
  std::string t_end_text;  // --t-end as given, named by a refused memory check
  std::string out;         // the store to write
  bool force = false;      // replace an existing `out` (never a campaign store)
};

// Progress of the run: `begin` once the checks have passed and before any work (where the CLI
// opens its report, so that a refused run leaves no --log behind), then `line` always shown and
// `update` rate-limited.
struct RunProgress {
  std::function<void()> begin;
  std::function<void(const std::string&)> line, update;
};

struct RunOutcome {
  std::string task_id;            // the task as stored (on a bed_file: the id names that bed)
  campaign::Execution execution;  // not done: recorded as failed in `out`, with its reason
};

// The bed file is read and the memory, the disk and the output gate are checked before anything
// is built; the store is written to a temporary file renamed onto `out` once its task verifies
// as done or failed (nothing at `out` otherwise). InputError (prefixed "run: " where it names
// the task's values) for bad input, RuntimeFailure for everything else.
RunOutcome run_one_task(const RunRequest& req, const RunProgress& progress);

}  // namespace rodperc::app
