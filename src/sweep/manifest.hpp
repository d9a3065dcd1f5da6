#pragma once
// Task manifests (docs/sweep_format.md): the canonical sweep plus one line per task (id,
// inputs, bed, estimated cost), for users to inspect, trim or split, and for
// `rodperc sweep --manifest` to run exactly those tasks. Reading re-derives every task from the
// embedded sweep: entries may be deleted, reordered or spread over several files, but an entry
// whose values no longer match its id (or the sweep section) is refused.
#include <nlohmann/json.hpp>
#include <string>

#include "core/output_file.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc {

inline constexpr int kManifestFormatVersion = 1;

struct Manifest {
  SweepSpec sweep;
  TaskTable table;  // the listed tasks, in file order, exactly as expand(sweep) makes them
};

// One entry: {"id","index","R","Lstar","A","n","seed","bed","est_rod_steps"} in that order.
nlohmann::ordered_json manifest_entry(const Task& t);

// The manifest text: valid JSON with one task per line, so that head/sed/split work on it.
// `tasks` must come from expand(spec) (any subset, any order).
std::string manifest_text(const SweepSpec& spec, const TaskTable& tasks);

// Through the output gate (core/output_file.hpp): written to a temporary file beside the path,
// flushed, then renamed into place, so a reader never sees half a manifest; never onto an HDF5
// file (a store) or the command's input, an existing file only with out.force. InputError if
// the place is not writable or a rule refuses.
void write_manifest(const OutputRequest& out, const SweepSpec& spec, const TaskTable& tasks);
// For library callers: a file at `path`, replacing an existing one (the gate's other rules hold).
void write_manifest(const std::string& path, const SweepSpec& spec, const TaskTable& tasks);

// Strict; InputError starting with the JSON path of the bad value ("/tasks/3/id: ...").
Manifest parse_manifest(const std::string& text, const std::string& source = "<string>");
Manifest read_manifest(const std::string& path);

}  // namespace rodperc
