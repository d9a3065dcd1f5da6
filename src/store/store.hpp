#pragma once
// The rodperc store (docs/store_layout.md): one HDF5 file holding a task table, its beds and
// every task's results. The single-task file of `rodperc run` is the 1-task case of the
// campaign store.
//
// Life of a store:
//   StoreWriter w = StoreWriter::create(path, spec, comm);  // collective: whole layout
//   w.begin_task(row);                                      // independent: attempts += 1
//   w.write_task(row, result);                              // independent: the row's slices
//   w.close();                                              // collective
// After create() the file's metadata never changes: every later write is an independent
// H5Dwrite into space allocated at creation (contiguous, unfiltered, fill time never), so a
// kill at any moment leaves a file that opens. A task's completion record (a magic number and
// the XXH64 of the bytes written for it) is written after its data; verify_task() re-reads the
// data and recomputes the hash, so a record that overtook its data reads "corrupt", never
// "done".
// The C API only: Open MPI's deprecated C++ bindings would need libmpi_cxx.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "core/units.hpp"
#include "dem/task.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {
struct BedStats;
}

namespace rodperc::store {

constexpr std::size_t kIdWidth = 64;        // bytes of /tasks/id, /tasks/bed_id, /beds/ids
constexpr std::size_t kReasonWidth = 512;   // bytes of /tasks/failure_reason
constexpr std::size_t kVersionWidth = 64;   // bytes of /tasks/code_version

enum class TaskState : int { Pending = 0, Done = 1, Failed = 2, Corrupt = 3 };
const char* to_string(TaskState s);  // "pending", "done", "failed", "corrupt"

// One row of the task table, fixed at creation.
struct TaskSlot {
  std::string id;       // stable id (at most kIdWidth bytes)
  TaskInput input;      // n may be kAutoN: resolved at creation
  int bed_index = 0;    // into StoreLayoutSpec::beds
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
  std::int64_t rod_offset = 0;   // first row of the task in /rods and /traj
  int n_rods = 0;
  int n_samples = 0;             // trajectory samples per rod
  double sample_interval_T = 0;  // time between samples
  std::int64_t contact_offset = 0;    // first row in /contacts/points
  std::int64_t contact_capacity = 0;  // rows reserved (n_rods * contact_sample_per_rod)
  std::int64_t trace_offset = 0;      // first row in /trace/*
  int n_trace = 0;                    // traced rods: min(trace_rods, n_rods), rows 0..n_trace-1
};

// What the file says about itself (root attributes and the task table).
struct StoreInfo {
  std::string path;
  std::string format;  // "rodperc-store"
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
  int task_row(const std::string& id) const;  // -1 if absent
  int bed_index(const std::string& id) const;  // -1 if absent
};

// The state of one task as verification found it.
struct TaskStatus {
  TaskState state = TaskState::Pending;
  std::string detail;           // why it is corrupt, or the failure reason
  std::uint64_t checksum = 0;   // XXH64 of the task's deterministic results (0 if none)
  int attempts = 0;             // begin_task() calls on this row
};

// Computed layout of a spec (validates every task: InputError naming the task).
StoreInfo plan_layout(const StoreLayoutSpec& spec);

// Bytes a store of `spec` occupies once created (its whole layout is allocated then):
// data_bytes exactly, metadata_bytes estimated (docs/store_layout.md, "Size").
struct StoreSize {
  std::uint64_t data_bytes = 0, metadata_bytes = 0, total_bytes = 0;
  std::uint64_t traj_bytes = 0;         // of which trajectories
  std::int64_t max_rods_per_task = 0;
  int max_samples = 0;
};
StoreSize estimate_store_size(const StoreLayoutSpec& spec);

class StoreFile;  // implementation

class StoreWriter {
 public:
  // Collective over `comm`: creates (truncates) `path` with the whole layout, writes the
  // task table and the meta text, flushes. MPI_COMM_SELF or an uninitialised MPI: POSIX file.
  static StoreWriter create(const std::string& path, const StoreLayoutSpec& spec,
                            MPI_Comm comm = MPI_COMM_SELF);
  // Collective: opens an existing store for writing (resume). InputError when the file is not
  // a rodperc store or has another format version.
  static StoreWriter open(const std::string& path, MPI_Comm comm = MPI_COMM_SELF);

  StoreWriter(StoreWriter&&) noexcept;
  StoreWriter& operator=(StoreWriter&&) noexcept;
  ~StoreWriter();  // closes (collective in parallel: close() explicitly there)

  const StoreInfo& info() const;

  // Independent operations on one row (any rank, any time, no metadata changes).
  void begin_task(int row);  // attempts += 1 (read-modify-write; one rank per row)
  // Writes the row's slices then its completion record. `rank` is recorded (not hashed).
  // The result must match the row's layout (rods, samples): RuntimeFailure otherwise. A failure
  // reason longer than kReasonWidth bytes is truncated.
  void write_task(int row, const TaskResult& result, int rank = 0);
  // A task that failed without results (exception, refused input): status failed, reason.
  void mark_failed(int row, const std::string& reason, int rank = 0);
  TaskStatus verify_task(int row);

  // Independent: the bed's data, stats and completion record.
  void write_bed(int bed_index, const Bed& bed, const BedStats& stats);
  TaskStatus verify_bed(int bed_index);

  void flush();  // collective
  void close();  // collective

 private:
  explicit StoreWriter(std::unique_ptr<StoreFile> f);
  std::unique_ptr<StoreFile> f_;
};

class StoreReader {
 public:
  // Read-only, serial (POSIX), works while a campaign writes the file. InputError when the
  // file is not a rodperc store or has another format version; H5Error when unreadable.
  explicit StoreReader(const std::string& path);
  StoreReader(StoreReader&&) noexcept;
  ~StoreReader();

  const StoreInfo& info() const;
  TaskStatus verify_task(int row);
  std::vector<TaskStatus> verify_all();
  // A done or failed task's result, bit-exact as written. RuntimeFailure when the row is
  // pending or corrupt.
  TaskResult read_task(int row);
  std::vector<std::int32_t> attempts();
  std::vector<std::int32_t> ranks();

  TaskStatus verify_bed(int bed_index);
  Bed read_bed(int bed_index);
  BedStats read_bed_stats(int bed_index);
  std::string meta(const std::string& name);  // "" when absent

 private:
  std::unique_ptr<StoreFile> f_;
};

// Standalone bed files (`rodperc bed`): format "rodperc-bed", one bed under /beds/<id>, in the
// same group layout as a store's beds. write_bed_h5 computes the bed statistics, writes to
// `<path>.tmp-XXXXXX` and renames. read_bed_h5 reads a bed file or a store (`bed_id` picks
// one when the store holds several), bit-exact.
void write_bed_h5(const Bed& bed, const std::string& path, const Material* material = nullptr);
Bed read_bed_h5(const std::string& path, const std::string& bed_id = "");
BedStats read_bed_stats_h5(const std::string& path, const std::string& bed_id = "");

// True when `path` starts with the HDF5 signature.
bool is_hdf5_file(const std::string& path);

}  // namespace rodperc::store
