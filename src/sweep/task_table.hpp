#pragma once
// The expanded task table of a sweep: one Task per (R, L*/A, n, seed), each with a stable id
// that is a hash of its physical inputs, so that stores, manifests and resumes can name a task
// independently of its position, the machine or the rank count.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "bed/bed.hpp"
#include "dem/task.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc {

// The bed a task runs in: the sweep's protocol with the task's seed (one bed per seed).
struct BedKey {
  std::string id;  // bed_protocol_id(protocol, material): the id the bed builder stamps on it
  BedProtocol protocol;
};

struct Task {
  int index = 0;     // position in the full expansion of its sweep
  std::string id;    // 16 lower-case hex digits
  TaskInput input;   // n resolved (never kAutoN), A canonical (1 for spheres)
  double Lstar = 0;  // Lstar_key(A, R), for display and grouping by (R, L*)
  BedKey bed;
  std::int64_t est_rod_steps = 0;  // n_rods * ceil(t_end / dt): an upper bound (no freezing)
  std::string origin;              // JSON path that produced it ("/grid/1", "/tasks/0")
};

struct TaskTable {
  std::vector<Task> tasks;
  std::vector<std::string> skipped;  // geometry-invalid combinations skipped (skip_invalid)

  std::vector<BedKey> beds() const;  // distinct, in order of first use
  // Positions in `tasks`, largest estimated cost first, ties by index: long tasks start
  // early, so no rank is left alone with one at the end of a campaign.
  std::vector<int> dispatch_order() const;
  std::int64_t total_est_rod_steps() const;
  // nullptr if absent. A scan: for more than a few look-ups, take id_index() once.
  const Task* find(std::string_view id) const;
  // Position in `tasks` by id; the keys view the tasks' ids, so it is valid while `tasks` is
  // not modified.
  std::unordered_map<std::string_view, std::size_t> id_index() const;
  // Throws InputError naming both tasks if two share an id (identical inputs).
  void check_unique() const;
};

// All tasks of a sweep in deterministic order: grids in file order, each R, then L* or A, then
// n, then seed; explicit tasks after. Geometry-invalid combinations are refused with the JSON
// path and the combination, or skipped and listed when spec.skip_invalid.
TaskTable expand(const SweepSpec& spec);

// The tasks expand(spec) makes before skipping invalid combinations: an upper bound, known
// without expanding (saturates at SIZE_MAX).
std::size_t count_tasks(const SweepSpec& spec);

// One task from its inputs (also for `rodperc run` without a sweep): validates the geometry
// with RodGeometry::from_A (InputError), resolves n = auto, sets the bed seed to in.seed,
// computes the id and the cost. bed_protocol.seed is ignored.
Task make_task(const TaskInput& in, const BedProtocol& bed_protocol, int index = 0);

// The same task on a bed the user gave (`rodperc run --bed`) instead of its protocol's: the id
// names the inputs and the bed actually used (a hash of the canonical JSON and the bed id),
// and the task's bed is that bed.
Task on_given_bed(const Task& t, const std::string& bed_id);

// Canonical JSON of a task's physical inputs, the text its id hashes.
nlohmann::json task_canonical_json(const TaskInput& in, const BedProtocol& bed);
std::string task_id(const TaskInput& in, const BedProtocol& bed);

// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3), and its hex form.
std::uint64_t fnv1a64(std::string_view bytes);
std::string hex16(std::uint64_t v);

}  // namespace rodperc
