#pragma once
// Internal: the file engine behind StoreWriter and StoreReader (store.hpp). It walks the
// schema (schema.hpp) to create a store with its whole layout (store_file_create.cpp), and to
// pack, digest, write, verify and read one task's rows (store_file.cpp). The facades only
// forward to it.
#include <array>
#include <cstdint>
#include <string>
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
  h5::Hid completion, attempts, rank_dset, beds_group;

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
  void write_task(int row, const TaskResult& r, int rk);
  void mark_failed(int row, const std::string& reason, int rk);
  // Reads the buffers a record covers (into *out when given); returns the verified status.
  TaskStatus verify(int row, std::vector<std::vector<unsigned char>>* out = nullptr);
  TaskResult read_task(int row);

  void require_row(int row) const;
  void require_writable() const;

 private:
  void read_info();
  void open_datasets();

  // Row geometry of a field's span for the task `row`.
  hsize_t rows(const schema::Field& f, const TaskLayout& t) const;
  hsize_t width(const schema::Field& f) const;
  hsize_t first(const schema::Field& f, int row, const TaskLayout& t) const;
  bool two_d(const schema::Field& f) const;
  void slab(bool write, std::size_t fi, int row, void* buf);
  std::size_t buffer_bytes(std::size_t fi, const TaskLayout& t) const;

  std::array<std::uint64_t, 4> read_record(hid_t dset, hsize_t row);
  void write_record(hid_t dset, hsize_t row, const std::array<std::uint64_t, 4>& r);
  void write_rank(int row, int r);

  // One buffer per result field; the result must fit the row's layout (RuntimeFailure).
  std::vector<std::vector<unsigned char>> pack(int row, const TaskResult& r) const;
  void check_result(int row, const TaskResult& r) const;
  // XXH64 of the task id, the record state and the hashed buffers in `use`.
  std::uint64_t digest(int row, std::uint64_t state,
                       const std::vector<std::vector<unsigned char>>& bufs,
                       const std::vector<bool>& use, std::uint64_t& bytes) const;
  // The fields a failure without data writes (status, reason, code version).
  static std::vector<bool> no_data_fields();
};

}  // namespace rodperc::store
