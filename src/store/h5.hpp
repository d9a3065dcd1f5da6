#pragma once
// Thin RAII and error layer over the HDF5 1.10 C API, shared by the store and the bed files.
// Every failing call throws H5Error (a RuntimeFailure) whose message names the operation, the
// file and HDF5's innermost reason; HDF5's own printing of its error stack is switched off.
// (The C API only: CMake defines OMPI_SKIP_MPICXX for every target.)
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace rodperc::h5 {

struct H5Error : RuntimeFailure {
  using RuntimeFailure::RuntimeFailure;
};

// Once per process: HDF5_USE_FILE_LOCKING=FALSE unless the user set it, H5open, silence the
// automatic error stack printing. Every function here calls it.
void init();

// True when `path` starts with the HDF5 signature (false when it cannot be read).
bool is_hdf5_file(const std::string& path);

// The innermost message of HDF5's current error stack ("" when empty).
std::string last_error();

[[noreturn]] void fail(const std::string& what, const std::string& file);

// An owned HDF5 identifier (file, group, dataset, dataspace, type, property list, attribute).
class Hid {
 public:
  Hid() = default;
  explicit Hid(hid_t id) : id_(id) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Hid& operator=(Hid&& o) noexcept;
  ~Hid() { reset(); }
  void reset();
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  hid_t release() {
    hid_t i = id_;
    id_ = -1;
    return i;
  }

 private:
  hid_t id_ = -1;
};

// Checks a returned id / status; `file` names the file in the message.
hid_t check(hid_t id, const std::string& what, const std::string& file);
void check_status(herr_t st, const std::string& what, const std::string& file);

// File access properties: MPI-IO on `comm` when `parallel`, else POSIX; file locking off.
Hid file_access(bool parallel, MPI_Comm comm, const std::string& file);

// Fixed-length, NUL-padded string type of `size` bytes.
Hid string_type(std::size_t size);

// Mapping of C++ types to memory and file types.
template <class T>
hid_t mem_type();
template <class T>
hid_t file_type();

// The preallocation policy of every dataset: contiguous, space allocated at creation, fill
// values never written, no object timestamps (a rewritten store is byte-for-byte the same).
Hid dataset_create_plist(const std::string& file);
Hid object_create_plist(const std::string& file);  // groups: no timestamps

// Groups and datasets. Empty dims: a scalar dataset.
Hid create_group(hid_t loc, const std::string& name, const std::string& file);
Hid open_group(hid_t loc, const std::string& name, const std::string& file);
bool exists(hid_t loc, const std::string& path);  // every component of a relative path
Hid create_dataset(hid_t loc, const std::string& name, hid_t ftype,
                   const std::vector<hsize_t>& dims, const std::string& units,
                   const std::string& description, const std::string& file);
Hid open_dataset(hid_t loc, const std::string& name, const std::string& file);
std::vector<hsize_t> dataset_dims(hid_t dset, const std::string& file);

// Hyperslab [start, start + count) of a dataset (as many dimensions as the dataset has).
void write_slab(hid_t dset, hid_t mtype, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, const void* buf, const std::string& file);
void read_slab(hid_t dset, hid_t mtype, const std::vector<hsize_t>& start,
               const std::vector<hsize_t>& count, void* buf, const std::string& file);
// Whole dataset (any shape, scalars included).
void write_whole(hid_t dset, hid_t mtype, const void* buf, const std::string& file);
void read_whole(hid_t dset, hid_t mtype, void* buf, const std::string& file);
template <class T>
std::vector<T> read_all(hid_t loc, const std::string& name, const std::string& file);
std::vector<std::string> read_strings(hid_t loc, const std::string& name, const std::string& file);

// Attributes (scalar or 1-D).
void attr(hid_t obj, const std::string& name, double v, const std::string& file);
void attr(hid_t obj, const std::string& name, std::int64_t v, const std::string& file);
void attr_u64(hid_t obj, const std::string& name, std::uint64_t v, const std::string& file);
void attr(hid_t obj, const std::string& name, const std::string& v, const std::string& file);
void attr(hid_t obj, const std::string& name, const std::vector<double>& v,
          const std::string& file);
inline void attr(hid_t obj, const std::string& name, int v, const std::string& file) {
  attr(obj, name, static_cast<std::int64_t>(v), file);
}
inline void attr(hid_t obj, const std::string& name, const char* v, const std::string& file) {
  attr(obj, name, std::string(v), file);
}
bool has_attr(hid_t obj, const std::string& name);
double attr_double(hid_t obj, const std::string& name, const std::string& file);
std::int64_t attr_int(hid_t obj, const std::string& name, const std::string& file);
std::uint64_t attr_u64(hid_t obj, const std::string& name, const std::string& file);
std::string attr_string(hid_t obj, const std::string& name, const std::string& file);
std::vector<double> attr_doubles(hid_t obj, const std::string& name, const std::string& file);

// Fixed-length string helpers: pack strings into `width`-byte NUL-padded records.
std::vector<char> pack_strings(const std::vector<std::string>& v, std::size_t width,
                               const std::string& what);
std::string unpack_string(const char* p, std::size_t width);

}  // namespace rodperc::h5
