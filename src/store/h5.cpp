#include "store/h5.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "store/test_hooks.hpp"

namespace rodperc::h5 {

void init() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Read by HDF5 when it opens a file; the property list setting below covers 1.10.7+.
    setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
    // (HDF5's exit handler, which crashes after a failed H5Fclose on a full disk, cannot be
    // switched off here: Debian's library is initialised when it is loaded, so H5dont_atexit
    // comes too late. The CLI ends with _Exit instead: src/cli/main.cpp.)
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

namespace {
herr_t walk_cb(unsigned, const H5E_error2_t* e, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  if (e && e->desc && *e->desc) out->push_back(e->desc);
  return 0;
}
}  // namespace

std::string last_error() {
  std::vector<std::string> msgs;  // innermost (most specific) first
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_cb, &msgs);
  H5Eclear2(H5E_DEFAULT);
  if (msgs.empty()) return "";
  if (msgs.size() == 1 || msgs.front() == msgs.back()) return msgs.front();
  return msgs.back() + " (" + msgs.front() + ")";
}

void fail(const std::string& what, const std::string& file) {
  std::string why = last_error();
  // The POSIX driver's message spells out time, descriptor, buffer and offsets: keep the
  // system's reason only ("No space left on device").
  if (const auto p = why.find("error message = '"); p != std::string::npos) {
    const auto b = p + 17, e = why.find('\'', b);
    const auto open = why.find(" (");
    why = why.substr(0, open) + " (" +
          why.substr(b, e == std::string::npos ? std::string::npos : e - b) + ")";
  }
  std::string msg = "HDF5: " + what + " failed for '" + file + "'";
  if (!why.empty()) msg += ": " + why;
  throw H5Error(msg);
}

Hid& Hid::operator=(Hid&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

void Hid::reset() {
  if (id_ >= 0) {
    // Files get closed through H5Fclose by their owners; everything else here.
    H5Idec_ref(id_);
    id_ = -1;
  }
}

hid_t check(hid_t id, const std::string& what, const std::string& file) {
  if (id < 0) fail(what, file);
  return id;
}

void check_status(herr_t st, const std::string& what, const std::string& file) {
  if (st < 0) fail(what, file);
}

Hid file_access(bool parallel, MPI_Comm comm, const std::string& file) {
  init();
  Hid fapl(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate(file access)", file));
  if (parallel) {
    check_status(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "H5Pset_fapl_mpio", file);
    check_status(H5Pset_all_coll_metadata_ops(fapl, true), "H5Pset_all_coll_metadata_ops", file);
    check_status(H5Pset_coll_metadata_write(fapl, true), "H5Pset_coll_metadata_write", file);
  } else {
    check_status(H5Pset_fapl_sec2(fapl), "H5Pset_fapl_sec2", file);
    // No data sieve buffer: it would hold a write back until the dataset is closed, where a
    // full disk shows up as an error nobody checks, and would let a completion record reach
    // the disk before the data written earlier. Every H5Dwrite goes to the file, or fails.
    check_status(H5Pset_sieve_buf_size(fapl, 0), "H5Pset_sieve_buf_size", file);
  }
#if H5_VERSION_GE(1, 10, 7)
  check_status(H5Pset_file_locking(fapl, false, true), "H5Pset_file_locking", file);
#endif
  return fapl;
}

Hid string_type(std::size_t size) {
  init();
  Hid t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t, size == 0 ? 1 : size);
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

template <>
hid_t mem_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t mem_type<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t mem_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
hid_t mem_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
hid_t mem_type<std::int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t mem_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t mem_type<std::int8_t>() {
  return H5T_NATIVE_INT8;
}
template <>
hid_t file_type<double>() {
  return H5T_IEEE_F64LE;
}
template <>
hid_t file_type<float>() {
  return H5T_IEEE_F32LE;
}
template <>
hid_t file_type<std::int64_t>() {
  return H5T_STD_I64LE;
}
template <>
hid_t file_type<std::uint64_t>() {
  return H5T_STD_U64LE;
}
template <>
hid_t file_type<std::int32_t>() {
  return H5T_STD_I32LE;
}
template <>
hid_t file_type<std::uint8_t>() {
  return H5T_STD_U8LE;
}
template <>
hid_t file_type<std::int8_t>() {
  return H5T_STD_I8LE;
}

Hid dataset_create_plist(const std::string& file) {
  init();
  Hid p(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate(dataset create)", file));
  check_status(H5Pset_layout(p, H5D_CONTIGUOUS), "H5Pset_layout", file);
  check_status(H5Pset_alloc_time(p, H5D_ALLOC_TIME_EARLY), "H5Pset_alloc_time", file);
  check_status(H5Pset_fill_time(p, H5D_FILL_TIME_NEVER), "H5Pset_fill_time", file);
  check_status(H5Pset_obj_track_times(p, false), "H5Pset_obj_track_times", file);
  return p;
}

Hid object_create_plist(const std::string& file) {
  init();
  Hid p(check(H5Pcreate(H5P_GROUP_CREATE), "H5Pcreate(group create)", file));
  check_status(H5Pset_obj_track_times(p, false), "H5Pset_obj_track_times", file);
  return p;
}

Hid create_group(hid_t loc, const std::string& name, const std::string& file) {
  Hid gcpl = object_create_plist(file);
  return Hid(check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT),
                   "creating group " + name, file));
}

Hid open_group(hid_t loc, const std::string& name, const std::string& file) {
  return Hid(check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "opening group " + name, file));
}

bool exists(hid_t loc, const std::string& path) {
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = path.find('/', pos);
    const std::string part = path.substr(0, slash);
    if (!part.empty() && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

Hid create_dataset(hid_t loc, const std::string& name, hid_t ftype,
                   const std::vector<hsize_t>& dims, const std::string& units,
                   const std::string& description, const std::string& file) {
  Hid space(check(dims.empty()
                      ? H5Screate(H5S_SCALAR)
                      : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                  "creating the dataspace of " + name, file));
  Hid dcpl = dataset_create_plist(file);
  Hid d(check(H5Dcreate2(loc, name.c_str(), ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
              "creating dataset " + name, file));
  attr(d, "units", units, file);
  if (!description.empty()) attr(d, "description", description, file);
  return d;
}

Hid open_dataset(hid_t loc, const std::string& name, const std::string& file) {
  return Hid(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "opening dataset " + name, file));
}

std::vector<hsize_t> dataset_dims(hid_t dset, const std::string& file) {
  Hid space(check(H5Dget_space(dset), "H5Dget_space", file));
  const int nd = H5Sget_simple_extent_ndims(space);
  if (nd < 0) fail("H5Sget_simple_extent_ndims", file);
  std::vector<hsize_t> dims(static_cast<std::size_t>(nd));
  if (nd > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

namespace {
void slab_io(bool write, hid_t dset, hid_t mtype, const std::vector<hsize_t>& start,
             const std::vector<hsize_t>& count, void* buf, const std::string& file) {
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  if (n == 0) return;
  Hid fspace(check(H5Dget_space(dset), "H5Dget_space", file));
  check_status(
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
      "selecting a hyperslab", file);
  Hid mspace(check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                   "H5Screate_simple", file));
  if (write) {
    store::test_hooks::before_write(file);
    check_status(H5Dwrite(dset, mtype, mspace, fspace, H5P_DEFAULT, buf), "H5Dwrite", file);
  } else {
    check_status(H5Dread(dset, mtype, mspace, fspace, H5P_DEFAULT, buf), "H5Dread", file);
  }
}
}  // namespace

void write_slab(hid_t dset, hid_t mtype, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, const void* buf, const std::string& file) {
  slab_io(true, dset, mtype, start, count, const_cast<void*>(buf), file);
}

void read_slab(hid_t dset, hid_t mtype, const std::vector<hsize_t>& start,
               const std::vector<hsize_t>& count, void* buf, const std::string& file) {
  slab_io(false, dset, mtype, start, count, buf, file);
}

void write_whole(hid_t dset, hid_t mtype, const void* buf, const std::string& file) {
  Hid space(check(H5Dget_space(dset), "H5Dget_space", file));
  if (H5Sget_simple_extent_npoints(space) == 0) return;
  check_status(H5Dwrite(dset, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), "H5Dwrite", file);
}

void read_whole(hid_t dset, hid_t mtype, void* buf, const std::string& file) {
  Hid space(check(H5Dget_space(dset), "H5Dget_space", file));
  if (H5Sget_simple_extent_npoints(space) == 0) return;
  check_status(H5Dread(dset, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), "H5Dread", file);
}

template <class T>
std::vector<T> read_all(hid_t loc, const std::string& name, const std::string& file) {
  Hid d = open_dataset(loc, name, file);
  const auto dims = dataset_dims(d, file);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  std::vector<T> v(n);
  if (n)
    check_status(H5Dread(d, mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
                 "reading " + name, file);
  return v;
}
template std::vector<double> read_all<double>(hid_t, const std::string&, const std::string&);
template std::vector<float> read_all<float>(hid_t, const std::string&, const std::string&);
template std::vector<std::int64_t> read_all<std::int64_t>(hid_t, const std::string&,
                                                          const std::string&);
template std::vector<std::uint64_t> read_all<std::uint64_t>(hid_t, const std::string&,
                                                            const std::string&);
template std::vector<std::int32_t> read_all<std::int32_t>(hid_t, const std::string&,
                                                          const std::string&);
template std::vector<std::uint8_t> read_all<std::uint8_t>(hid_t, const std::string&,
                                                          const std::string&);
template std::vector<std::int8_t> read_all<std::int8_t>(hid_t, const std::string&,
                                                        const std::string&);

std::vector<std::string> read_strings(hid_t loc, const std::string& name, const std::string& file) {
  Hid d = open_dataset(loc, name, file);
  Hid t(check(H5Dget_type(d), "H5Dget_type " + name, file));
  if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0)
    throw H5Error("'" + file + "': dataset " + name + " is not a fixed-length string dataset");
  const std::size_t w = H5Tget_size(t);
  const auto dims = dataset_dims(d, file);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  std::vector<char> buf(n * w);
  Hid mt = string_type(w);
  if (n)
    check_status(H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "reading " + name,
                 file);
  std::vector<std::string> out(n);
  for (hsize_t i = 0; i < n; ++i) out[i] = unpack_string(buf.data() + i * w, w);
  return out;
}

namespace {
void write_attr(hid_t obj, const std::string& name, hid_t ftype, hid_t mtype, hid_t space,
                const void* buf, const std::string& file) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  H5Eclear2(H5E_DEFAULT);
  Hid a(check(H5Acreate2(obj, name.c_str(), ftype, space, H5P_DEFAULT, H5P_DEFAULT),
              "creating attribute " + name, file));
  check_status(H5Awrite(a, mtype, buf), "writing attribute " + name, file);
}
Hid scalar_space(const std::string& file) {
  return Hid(check(H5Screate(H5S_SCALAR), "H5Screate", file));
}
Hid open_attr(hid_t obj, const std::string& name, const std::string& file) {
  return Hid(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "opening attribute " + name, file));
}
}  // namespace

void attr(hid_t obj, const std::string& name, double v, const std::string& file) {
  Hid s = scalar_space(file);
  write_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, s, &v, file);
}
void attr(hid_t obj, const std::string& name, std::int64_t v, const std::string& file) {
  Hid s = scalar_space(file);
  write_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, s, &v, file);
}
void attr_u64(hid_t obj, const std::string& name, std::uint64_t v, const std::string& file) {
  Hid s = scalar_space(file);
  write_attr(obj, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, s, &v, file);
}
void attr(hid_t obj, const std::string& name, const std::string& v, const std::string& file) {
  Hid s = scalar_space(file);
  Hid t = string_type(v.size());
  std::string buf = v.empty() ? std::string(1, '\0') : v;
  write_attr(obj, name, t, t, s, buf.data(), file);
}
void attr(hid_t obj, const std::string& name, const std::vector<double>& v,
          const std::string& file) {
  const hsize_t n = v.size();
  Hid s(check(H5Screate_simple(1, &n, nullptr), "H5Screate_simple", file));
  write_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, s, v.data(), file);
}

bool has_attr(hid_t obj, const std::string& name) {
  const htri_t r = H5Aexists(obj, name.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

double attr_double(hid_t obj, const std::string& name, const std::string& file) {
  Hid a = open_attr(obj, name, file);
  double v = 0;
  check_status(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "reading attribute " + name, file);
  return v;
}
std::int64_t attr_int(hid_t obj, const std::string& name, const std::string& file) {
  Hid a = open_attr(obj, name, file);
  std::int64_t v = 0;
  check_status(H5Aread(a, H5T_NATIVE_INT64, &v), "reading attribute " + name, file);
  return v;
}
std::uint64_t attr_u64(hid_t obj, const std::string& name, const std::string& file) {
  Hid a = open_attr(obj, name, file);
  std::uint64_t v = 0;
  check_status(H5Aread(a, H5T_NATIVE_UINT64, &v), "reading attribute " + name, file);
  return v;
}
std::string attr_string(hid_t obj, const std::string& name, const std::string& file) {
  Hid a = open_attr(obj, name, file);
  Hid t(check(H5Aget_type(a), "H5Aget_type " + name, file));
  if (H5Tget_class(t) != H5T_STRING)
    throw H5Error("'" + file + "': attribute " + name + " is not a string");
  {
    // An array of strings would be read past the one value below.
    Hid sp(check(H5Aget_space(a), "H5Aget_space " + name, file));
    if (H5Sget_simple_extent_npoints(sp) != 1)
      throw H5Error("'" + file + "': attribute " + name + " is not a single string");
  }
  if (H5Tis_variable_str(t) > 0) {  // written by another tool (h5py writes variable-length)
    char* p = nullptr;
    Hid mt(H5Tcopy(H5T_C_S1));
    H5Tset_size(mt, H5T_VARIABLE);
    // HDF5 converts no string between character sets: read h5py's UTF-8 as UTF-8.
    H5Tset_cset(mt, H5Tget_cset(t));
    check_status(H5Aread(a, mt, &p), "reading attribute " + name, file);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t w = H5Tget_size(t);
  std::vector<char> buf(w + 1, '\0');
  Hid mt = string_type(w);
  H5Tset_cset(mt, H5Tget_cset(t));
  check_status(H5Aread(a, mt, buf.data()), "reading attribute " + name, file);
  return unpack_string(buf.data(), w);
}
std::vector<double> attr_doubles(hid_t obj, const std::string& name, const std::string& file) {
  Hid a = open_attr(obj, name, file);
  Hid s(check(H5Aget_space(a), "H5Aget_space", file));
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<double> v(static_cast<std::size_t>(n < 0 ? 0 : n));
  if (!v.empty())
    check_status(H5Aread(a, H5T_NATIVE_DOUBLE, v.data()), "reading attribute " + name, file);
  return v;
}

std::vector<char> pack_strings(const std::vector<std::string>& v, std::size_t width,
                               const std::string& what) {
  std::vector<char> buf(v.size() * width, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i].size() > width)
      throw InputError(what + " '" + v[i] + "' is too long: at most " + std::to_string(width) +
                       " characters");
    std::memcpy(buf.data() + i * width, v[i].data(), v[i].size());
  }
  return buf;
}

std::string unpack_string(const char* p, std::size_t width) {
  std::size_t n = 0;
  while (n < width && p[n] != '\0') ++n;
  return std::string(p, n);
}

bool is_hdf5_file(const std::string& path) {
  FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) return false;
  unsigned char sig[8] = {};
  const std::size_t n = std::fread(sig, 1, 8, fp);
  std::fclose(fp);
  static const unsigned char want[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  return n == 8 && std::memcmp(sig, want, 8) == 0;
}

}  // namespace rodperc::h5
