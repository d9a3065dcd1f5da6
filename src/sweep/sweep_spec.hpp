#pragma once
// A sweep file (docs/sweep_format.md): material, bed protocol, run parameters and the task
// grid, parsed strictly. Every refusal is an InputError whose message starts with the JSON
// path of the offending value, so a user finds the line to fix. to_json() gives the canonical
// form (all defaults filled in, ranges expanded, sorted keys): stores record it and compare it
// on resume, and task ids hash parts of it.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "core/units.hpp"
#include "dem/task.hpp"

namespace rodperc {

inline constexpr int kSweepFormatVersion = 1;

// One grid: the Cartesian product R x (L* or A) x n x mu x seeds, expanded in that order.
struct GridSpec {
  std::vector<double> R;
  bool by_Lstar = true;        // values are L* (true) or A (false)
  std::vector<double> values;  // L* or A
  std::vector<int> n;          // kAutoN (0) stands for "auto"
  // Sliding friction coefficients (docs/physics.md section 3.1); empty: the sweep's run mu.
  std::vector<double> mu;
  std::vector<std::uint64_t> seeds;
  std::string path;  // JSON path in the source ("/grid" or "/grid/1"), for messages only
};

// One entry of "tasks".
struct ExplicitTask {
  double R = 7.0;
  bool by_Lstar = true;
  double value = 0.43;  // L* or A
  int n = kAutoN;
  std::uint64_t seed = 1;
  // Run parameters of this task that differ from the sweep's "run" (e.g. a dt_fraction of a
  // convergence study), as given: an object of "run" keys, validated; empty when none.
  nlohmann::json run_override = nlohmann::json::object();
  std::string path;  // "/tasks/3", for messages only
};

// The sweep's run parameters with an explicit task's overrides applied.
RunParams apply_run_override(const RunParams& base, const ExplicitTask& t);

struct SweepSpec {
  std::string name;
  std::string description;
  Material material;
  BedProtocol bed;  // bed.seed is unused: every task's bed is built with the task's seed
  RunParams run;
  // Dispatch, not physics (kept out of RunParams and every task id): rods per block when a
  // task is split across workers; 0 = automatic (docs/sweep_format.md, "rods_per_block").
  int rods_per_block = 0;
  std::vector<GridSpec> grids;
  std::vector<ExplicitTask> tasks;
  bool skip_invalid = false;  // skip geometry-invalid grid combinations instead of refusing
  std::string source;         // file name or "<string>", for messages only

  // Canonical JSON: deterministic (sorted keys, shortest round-trip numbers), idempotent
  // through from_json. A single grid is an object, several an array.
  nlohmann::json to_json() const;

  // Strict parse; throws InputError("<json path>: ...").
  static SweepSpec from_json(const nlohmann::json& j, const std::string& source = "<json>");
  // The same for a spec embedded in a bigger document at JSON pointer base_path (a manifest's
  // "/sweep"), so that messages name the path in that document.
  static SweepSpec from_json_at(const nlohmann::json& j, const std::string& source,
                                const std::string& base_path);
  static SweepSpec parse(const std::string& text, const std::string& source = "<string>");
  static SweepSpec from_file(const std::string& path);
};

// Human-readable differences of the canonical forms, one line per differing JSON path:
// "/run/t_end_T: 200.0 vs 100.0" (a's value first). Empty when the specs are equal.
std::vector<std::string> diff_specs(const SweepSpec& a, const SweepSpec& b);

// Generic form of the above for any two JSON values (used for manifests too).
std::vector<std::string> diff_json(const nlohmann::json& a, const nlohmann::json& b,
                                   const std::string& path = "");

// Canonical JSON of the three parameter structs (every field, sorted keys). The bed's seed is
// left out (each task's seed is its bed's seed); task ids add it back.
nlohmann::json material_to_json(const Material& m);
// -0 as 0 in every floating-point input (material, run, bed protocol, R and A): -0 == 0 gives
// bitwise the same physics, so it must give the same canonical JSON and task id.
void canonicalise_zeros(TaskInput& in);
void canonicalise_zeros(BedProtocol& b);
nlohmann::json run_to_json(const RunParams& r);
nlohmann::json bed_to_json(const BedProtocol& b);

// Read-only view of the bounded numeric keys of the parameter tables above (material, run,
// bed), as the reader checks them: the JSON path of the key in a sweep file, whether it must
// be an integer, and its range (an end at +-1e308 is no bound). For tests that walk the table.
struct SweepKeyBounds {
  std::string path;  // "/run/n_rods"
  bool integer = false;
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
};
std::vector<SweepKeyBounds> sweep_key_bounds();

// The key table of docs/sweep_format.md for a section ("material", "run" or "bed"), generated
// from its parameter table (`rodperc parameters SECTION` prints it; a test compares the docs).
std::string parameter_table_markdown(const std::string& section);

}  // namespace rodperc
