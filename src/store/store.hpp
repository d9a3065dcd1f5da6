#pragma once
// The rodperc store (docs/store_layout.md), its facades: one HDF5 file holding a task table, its
// beds and every task's results. The single-task file of `rodperc run` is the 1-task case of the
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
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "dem/task.hpp"
#include "store/layout.hpp"

namespace rodperc {
struct BedStats;
}

namespace rodperc::store {

class StoreFile;  // the file engine (store_file.hpp)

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

  // A task in blocks of rods (docs/store_layout.md, "Tasks in blocks"). write_rods: the rows
  // of rods [rod_begin, rod_begin + block.rods.size()) from a done run_task over that range,
  // then each rod's /rods/checksum; nothing per task, no record. verify_rods: per rod of the
  // row, 1 when its checksum matches its rows. read_rods: every rod of the row as stored
  // (RuntimeFailure unless all verify), the per-task values left for combine_rods.
  // write_task_rows: write_task without the per-rod rows (they are stored with these bytes).
  void write_rods(int row, int rod_begin, const TaskResult& block, int rank = 0);
  std::vector<char> verify_rods(int row);
  TaskResult read_rods(int row);
  void write_task_rows(int row, const TaskResult& result, int rank = 0);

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
  std::vector<char> verify_rods(int row);  // per rod: 1 when written and verified
  std::vector<std::int32_t> attempts();
  std::vector<std::int32_t> ranks();

  TaskStatus verify_bed(int bed_index);
  Bed read_bed(int bed_index);
  BedStats read_bed_stats(int bed_index);
  std::string meta(const std::string& name);  // "" when absent

 private:
  std::unique_ptr<StoreFile> f_;
};

}  // namespace rodperc::store
