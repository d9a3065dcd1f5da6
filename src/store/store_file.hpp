#pragma once
// Internal: the file engine behind StoreWriter and StoreReader (store.hpp). It walks the
// schema (schema.hpp) to create a store with its whole layout (store_file_create.cpp), and to
// pack, digest, write, verify and read one task's rows (store_file.cpp). The facades only
// forward to it.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "store/h5.hpp"
#include "store/layout.hpp"
#include "store/schema.hpp"

namespace rodperc::store {

// An HDF5 type pair of a schema element type, valid while the holder lives (string types are
// created on demand).
struct TypePair {
  h5::Hid owned;
  hid_t file = -1, mem = -1;
};
TypePair types_of(schema::Ty t, std::size_t strw);

class StoreFile {
 public:
  std::string path;
  h5::Hid file;
  bool parallel = false;
  int rank = 0;
  bool writable = false;
  StoreInfo info;
  std::vector<h5::Hid> field_dsets;  // parallel to schema::result_fields()
  h5::Hid completion, attempts, rank_dset, rod_checksum, beds_group;

  ~StoreFile();

  // ---- creation and opening (store_file_create.cpp) ----
  // Collective over comm: the whole layout, the task table, the meta text, flushed.
  void create(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm);
  // Collective when writing in parallel; InputError when `p` is not a store of this format.
  void open(const std::string& p, bool write, MPI_Comm comm);
  // Closes every handle, even after a failure, then reports the first failure: a write that
  // HDF5 still held (a full disk) must not pass as a clean close.
  void close();

  // ---- one task's rows (store_file.cpp) ----
  void begin_task(int row);  // attempts += 1
  // write_rod_rows false: the per-task rows and the record only (a combine, whose rods are
  // in the store already with the same bytes).
  void write_task(int row, const TaskResult& r, int rk, bool write_rod_rows = true);
  // Rods [rb, rb + r.rods.size()) of the task (a block: r.rods[0] is rod rb, the arrays hold
  // those rods only): their rows, then their /rods/checksum. No per-task row, no record.
  void write_rods(int row, int rb, const TaskResult& r, int rk);
  // Per rod of the task: 1 when its /rods/checksum matches its rows. With `out`: every rod's
  // rows unpacked into it (rods, trajectories, traces, contact points; no per-task values).
  std::vector<char> verify_rods(int row, TaskResult* out = nullptr);
  void mark_failed(int row, const std::string& reason, int rk);
  // Reads the buffers a record covers (into *out when given); returns the verified status.
  TaskStatus verify(int row, std::vector<std::vector<unsigned char>>* out = nullptr);
  TaskResult read_task(int row);

  void require_row(int row) const;
  void require_writable() const;

 private:
  // ---- the steps of create, in order (store_file_create.cpp) ----
  // The datasets of /rods that only creation writes (the rod checksums stay open).
  struct RodIndexDatasets {
    h5::Hid task_row, rod;
  };
  void create_file(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm);
  void write_root_attributes();
  std::vector<h5::Hid> create_task_table(hid_t g_tasks);  // the columns, in table order
  void create_result_datasets();
  void write_bin_edges(hid_t dataset, const schema::Field& f) const;  // histograms only
  RodIndexDatasets create_rod_datasets(hid_t g_rods);
  h5::Hid create_bed_groups();  // returns /beds/ids
  std::vector<std::pair<h5::Hid, std::string>> create_meta(
      hid_t g_meta, const std::map<std::string, std::string>& meta);
  // Rank 0 only: the contents known at creation.
  void write_task_columns(const std::vector<h5::Hid>& columns);
  void write_pending_state();  // attempts 0, rank -1, every task record and result zero
  void write_rod_index(const RodIndexDatasets& rods);
  void write_bed_ids(hid_t ids);
  void write_pending_beds();  // every bed's record: not written
  void write_meta(const std::vector<std::pair<h5::Hid, std::string>>& metas);

  void read_info();
  void open_datasets();

  // Row geometry of a field's span for the task `row`.
  // Row geometry of a field's span for the task `row` (the whole task) or its rods [rb, re).
  hsize_t rows(const schema::Field& f, const TaskLayout& t) const;
  hsize_t rows_in(const schema::Field& f, const TaskLayout& t, int rb, int re) const;
  hsize_t width(const schema::Field& f) const;
  hsize_t first_in(const schema::Field& f, int row, const TaskLayout& t, int rb) const;
  bool two_d(const schema::Field& f) const;
  void slab(bool write, std::size_t fi, int row, void* buf);
  void slab_in(bool write, std::size_t fi, int row, int rb, int re, void* buf);
  std::size_t buffer_bytes(std::size_t fi, const TaskLayout& t) const;
  std::size_t buffer_bytes_in(std::size_t fi, const TaskLayout& t, int rb, int re) const;

  std::array<std::uint64_t, 4> read_record(hid_t dset, hsize_t row);
  void write_record(hid_t dset, hsize_t row, const std::array<std::uint64_t, 4>& r);
  void write_rank(int row, int r);

  // One buffer per result field; the result must fit the row's layout (RuntimeFailure).
  std::vector<std::vector<unsigned char>> pack(int row, const TaskResult& r) const;
  // The per-rod buffers (Rod, Traj, Trace, Contact spans) of rods [rb, re) from `r`, whose
  // rods[0] is rod rb.
  void pack_rods(int row, int rb, int re, const TaskResult& r,
                 std::vector<std::vector<unsigned char>>& bufs) const;
  void unpack_rods(int row, const std::vector<std::vector<unsigned char>>& bufs, int rods_done,
                   TaskResult& r) const;
  // XXH64 per rod of rods [rb, re) (task id, rod index, the rod's rows of every hashed per-rod
  // field in schema order; never 0) from buffers packed for that range.
  std::vector<std::uint64_t> rod_digests(int row, int rb, int re,
                                         const std::vector<std::vector<unsigned char>>& bufs) const;
  void write_rod_checksums(int row, int rb, const std::vector<std::uint64_t>& sums);
  void check_result(int row, const TaskResult& r, int rb = 0, int re = -1) const;
  // XXH64 of the task id, the record state and the hashed buffers in `use`.
  std::uint64_t digest(int row, std::uint64_t state,
                       const std::vector<std::vector<unsigned char>>& bufs,
                       const std::vector<bool>& use, std::uint64_t& bytes) const;
  // The fields a failure without data writes (status, reason, code version).
  static std::vector<bool> no_data_fields();
};

}  // namespace rodperc::store
