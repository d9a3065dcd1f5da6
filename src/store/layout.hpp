#pragma once
// The layout types of the rodperc store (docs/store_layout.md): what a store holds, fixed at
// creation. Shared by the file engine, the bed groups, the facades (store.hpp) and every
// reader of a store's task table, without pulling in HDF5 or MPI.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "core/units.hpp"
#include "dem/task.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc::store {

// The root `format` attribute of a store; bed files and index files have their own.
inline constexpr const char* kStoreFormat = "rodperc-store";

constexpr std::size_t kIdWidth = 64;       // bytes of /tasks/id, /tasks/bed_id, /beds/ids
constexpr std::size_t kReasonWidth = 512;  // bytes of /tasks/failure_reason
constexpr std::size_t kVersionWidth = 64;  // bytes of /tasks/code_version

enum class TaskState : int { Pending = 0, Done = 1, Failed = 2, Corrupt = 3 };
const char* to_string(TaskState s);  // "pending", "done", "failed", "corrupt"

// One row of the task table, fixed at creation.
struct TaskSlot {
  std::string id;     // stable id (at most kIdWidth bytes)
  TaskInput input;    // n may be kAutoN: resolved at creation
  int bed_index = 0;  // into StoreLayoutSpec::beds
};

// One bed of the store, fixed at creation (its data may be written later: write_bed).
struct BedSlot {
  std::string id;
  std::int64_t n_spheres = 0;
  std::string origin = "protocol";  // "protocol" or "import:<file>"
  BedProtocol protocol;             // meaningful when origin == "protocol"
  // Statistics stored with the bed: compute_bed_stats(bed, stats_r_max_d_L, stats_bins).
  int stats_bins = 200;
  double stats_r_max_d_L = 4.0;
};
BedSlot bed_slot(const Bed& bed);

struct StoreLayoutSpec {
  std::string kind = "campaign";  // "task" for the file of `rodperc run`
  Material material;              // shared by every task and bed of the store
  std::vector<TaskSlot> tasks;
  std::vector<BedSlot> beds;
  // Text stored as /meta/<name> (one fixed-length string each), e.g. "sweep": the canonical
  // sweep JSON, "manifest". Fixed at creation.
  std::map<std::string, std::string> meta;
};

// A row of the task table as stored: the slot plus everything derived at creation.
struct TaskLayout {
  std::string id;
  TaskInput input;  // n resolved
  int bed_index = 0;
  std::string bed_id;
  RodGeometry geometry;
  // /tasks/Lstar: Lstar_key(A, R) when planned, the stored value when read, so that whatever
  // groups or shows tasks by L* uses the key a join on /tasks meets (geometry.Lstar is A / R,
  // unrounded).
  double Lstar = 0;
  std::int64_t rod_offset = 0;  // first row of the task in /rods and /traj
  int n_rods = 0;
  int n_samples = 0;                  // trajectory samples per rod
  double sample_interval_T = 0;       // time between samples
  std::int64_t contact_offset = 0;    // first row in /contacts/points
  std::int64_t contact_capacity = 0;  // rows reserved (n_rods * contact_sample_per_rod)
  std::int64_t trace_offset = 0;      // first row in /trace/*
  int n_trace = 0;                    // traced rods: min(trace_rods, n_rods), rows 0..n_trace-1
};

// What the file says about itself (root attributes and the task table).
struct StoreInfo {
  std::string path;
  std::string format;  // kStoreFormat
  int format_version = 0;
  std::string code_version;  // of the code that created the store
  std::string kind;
  Material material;
  std::int64_t n_rods_total = 0;
  int max_samples = 0;
  std::int64_t contact_capacity_total = 0;
  std::int64_t n_trace_total = 0;  // rows of /trace/*
  std::vector<TaskLayout> tasks;
  std::vector<BedSlot> beds;
  int task_row(const std::string& id) const;   // -1 if absent
  int bed_index(const std::string& id) const;  // -1 if absent
};

// The state of one task as verification found it.
struct TaskStatus {
  TaskState state = TaskState::Pending;
  std::string detail;          // why it is corrupt, or the failure reason
  std::uint64_t checksum = 0;  // XXH64 of the task's deterministic results (0 if none)
  int attempts = 0;            // begin_task() calls on this row
};

// Computed layout of a spec (validates every task: InputError naming the task).
StoreInfo plan_layout(const StoreLayoutSpec& spec);

namespace detail {
// Completion records of tasks and beds: [magic, checksum, state, bytes] (u64 x 4).
constexpr std::uint64_t kRecordMagic = 0x31504d4f43504452ULL;  // "RDPCOMP1" little-endian
enum RecordState : std::uint64_t { kRecDone = 1, kRecFailedWithData = 2, kRecFailedNoData = 3 };
}  // namespace detail

}  // namespace rodperc::store
