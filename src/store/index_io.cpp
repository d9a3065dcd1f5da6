#include "store/index_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/version.hpp"
#include "store/h5.hpp"
#include "store/hdf5_output.hpp"
#include "store/layout.hpp"
#include "store/space.hpp"
#include "store/store_lock.hpp"
#include "store/update_in_place.hpp"

namespace rodperc::store {

namespace {

using h5::Hid;
using rodperc::Column;
using rodperc::Table;

constexpr const char* kIndexGroup = "index";
constexpr const char* kTmpGroup = "index.tmp";
constexpr const char* kIndexFormat = "rodperc-index";
constexpr const char* kIndexFileFormat = "rodperc-index-file";  // the file of index --out

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += ';';
    s += x;
  }
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= s.size() && !s.empty()) {
    const std::size_t b = s.find(';', a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

Hid open_store(const std::string& path, bool write) {
  h5::init();
  if (!h5::is_hdf5_file(path)) {
    if (::access(path.c_str(), F_OK) != 0 && errno == ENOENT)
      throw InputError("store '" + path + "' does not exist");
    if (::access(path.c_str(), R_OK) != 0)
      throw RuntimeFailure("cannot open store '" + path + "': " + std::strerror(errno));
    throw InputError("'" + path + "' is not an HDF5 file (not a rodperc store)");
  }
  Hid fapl = h5::file_access(false, MPI_COMM_SELF, path);
  Hid f(H5Fopen(path.c_str(), write ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl));
  if (!f.valid())
    h5::fail(std::string("opening the store") + (write ? " for writing its index" : ""), path);
  std::string fmt;
  try {
    if (h5::has_attr(f, "format")) fmt = h5::attr_string(f, "format", path);
  } catch (const std::exception&) {
    fmt = "(not a string)";
  }
  if (fmt != kStoreFormat && fmt != kIndexFileFormat)
    throw InputError("'" + path + "' is not a rodperc store");
  return f;
}

void write_table(hid_t parent, const Table& t, const std::string& F) {
  Hid g = h5::create_group(parent, t.name, F);
  h5::attr(g, "description", t.description, F);
  h5::attr(g, "rows", static_cast<std::int64_t>(t.rows), F);
  std::vector<std::string> names;
  for (const Column& c : t.columns) names.push_back(c.name);
  h5::attr(g, "columns", join(names), F);
  h5::attr(g, "key_columns", join(t.key_columns), F);
  for (const Column& c : t.columns) {
    std::vector<hsize_t> dims{static_cast<hsize_t>(t.rows)};
    if (c.width > 1) dims.push_back(static_cast<hsize_t>(c.width));
    const std::string what = "/index/" + t.name + "/" + c.name;
    if (c.kind == Column::Kind::Str) {
      std::size_t w = 1;
      for (const auto& s : c.s) w = std::max(w, s.size());
      Hid ft = h5::string_type(w);
      Hid d = h5::create_dataset(g, c.name, ft, dims, c.units, c.description, F);
      if (!c.family.empty()) h5::attr(d, "family", c.family, F);
      if (t.rows) {
        const std::vector<char> buf = h5::pack_strings(c.s, w, what);
        h5::write_whole(d, ft, buf.data(), F);
      }
    } else if (c.kind == Column::Kind::I64) {
      Hid d = h5::create_dataset(g, c.name, h5::file_type<std::int64_t>(), dims, c.units,
                                 c.description, F);
      if (!c.family.empty()) h5::attr(d, "family", c.family, F);
      if (t.rows) h5::write_whole(d, h5::mem_type<std::int64_t>(), c.i.data(), F);
    } else {
      Hid d =
          h5::create_dataset(g, c.name, h5::file_type<double>(), dims, c.units, c.description, F);
      if (!c.family.empty()) h5::attr(d, "family", c.family, F);
      if (t.rows) h5::write_whole(d, h5::mem_type<double>(), c.f.data(), F);
    }
  }
}

Table read_table(hid_t parent, const std::string& name, const std::string& F) {
  Hid g = h5::open_group(parent, name, F);
  Table t;
  t.name = name;
  t.description = h5::attr_string(g, "description", F);
  t.rows = static_cast<std::size_t>(h5::attr_int(g, "rows", F));
  t.key_columns = split(h5::attr_string(g, "key_columns", F));
  for (const std::string& cn : split(h5::attr_string(g, "columns", F))) {
    Hid d = h5::open_dataset(g, cn, F);
    const auto dims = h5::dataset_dims(d, F);
    Hid ty(h5::check(H5Dget_type(d), "H5Dget_type " + cn, F));
    const H5T_class_t cls = H5Tget_class(ty);
    Column::Kind kind = cls == H5T_STRING    ? Column::Kind::Str
                        : cls == H5T_INTEGER ? Column::Kind::I64
                                             : Column::Kind::F64;
    const std::size_t width = dims.size() > 1 ? static_cast<std::size_t>(dims[1]) : 1;
    const std::string units = h5::has_attr(d, "units") ? h5::attr_string(d, "units", F) : "";
    const std::string desc =
        h5::has_attr(d, "description") ? h5::attr_string(d, "description", F) : "";
    const std::string fam = h5::has_attr(d, "family") ? h5::attr_string(d, "family", F) : "";
    Column& c = t.add(cn, kind, units, desc, width, fam);
    (void)c;
  }
  t.resize(t.rows);
  if (t.rows == 0) return t;
  for (Column& c : t.columns) {
    if (c.kind == Column::Kind::Str) {
      c.s = h5::read_strings(g, c.name, F);
    } else if (c.kind == Column::Kind::I64) {
      c.i = h5::read_all<std::int64_t>(g, c.name, F);
    } else {
      c.f = h5::read_all<double>(g, c.name, F);
    }
  }
  return t;
}

}  // namespace

namespace {

// Bytes the new /index will take: its data plus about 2 KB of metadata per dataset, doubled
// for the B-tree and heap growth of the groups (generous: this only sizes a reservation).
std::uint64_t index_bytes(const std::vector<Table>& tables) {
  std::uint64_t b = 256 * 1024;
  for (const Table& t : tables)
    for (const Column& c : t.columns) {
      std::size_t w = 8;
      if (c.kind == Column::Kind::Str)
        for (const auto& x : c.s) w = std::max(w, x.size());
      b += 2048 + static_cast<std::uint64_t>(t.rows) *
                      static_cast<std::uint64_t>(std::max<std::size_t>(c.width, 1)) * w;
    }
  return 2 * b;
}

void write_index_group(hid_t f, const std::vector<Table>& tables, const IndexSummary& sum,
                       const IndexAttributes& attrs, const std::string& F) {
  if (h5::exists(f, kTmpGroup))
    h5::check_status(H5Ldelete(f, kTmpGroup, H5P_DEFAULT), "removing a leftover /index.tmp", F);
  {
    Hid g = h5::create_group(f, kTmpGroup, F);
    h5::attr(g, "format", kIndexFormat, F);
    h5::attr(g, "index_version", static_cast<std::int64_t>(sum.index_version), F);
    h5::attr(g, "code_version", std::string(kCodeVersion), F);
    h5::attr(g, "layout_doc", "docs/index.md", F);
    h5::attr(g, "tasks_used", sum.tasks_used, F);
    h5::attr(g, "tasks_excluded", sum.tasks_excluded, F);
    h5::attr(g, "unfitted", sum.unfitted, F);
    h5::attr(g, "R_p", sum.R_p, F);
    for (const auto& [k, v] : attrs.text) h5::attr(g, k, v, F);
    for (const auto& [k, v] : attrs.numbers) h5::attr(g, k, v, F);
    std::vector<std::string> names;
    for (const Table& t : tables) {
      write_table(g, t, F);
      names.push_back(t.name);
    }
    h5::attr(g, "tables", join(names), F);
    h5::attr(g, "complete", static_cast<std::int64_t>(1), F);
  }
  h5::check_status(H5Fflush(f, H5F_SCOPE_GLOBAL), "flushing the new index", F);
  if (h5::exists(f, kIndexGroup))
    h5::check_status(H5Ldelete(f, kIndexGroup, H5P_DEFAULT), "removing the previous /index", F);
  h5::check_status(H5Lmove(f, kTmpGroup, f, kIndexGroup, H5P_DEFAULT, H5P_DEFAULT),
                   "renaming /index.tmp to /index", F);
  h5::check_status(H5Fflush(f, H5F_SCOPE_GLOBAL), "flushing", F);
}

// Closes a file, throwing on failure (a Hid would only drop the reference).
void close_file(Hid& f, const std::string& F) {
  if (!f.valid()) return;
  h5::check_status(H5Fclose(f.release()), "closing", F);
}

}  // namespace

void write_index(const std::string& path, const std::vector<Table>& tables,
                 const IndexSummary& summary, const IndexAttributes& attrs) {
  update_in_place(
      path, "index", index_bytes(tables),
      [&] { Hid probe = open_store(path, false); },  // InputError for a foreign file
      [&] {
        Hid f = open_store(path, true);
        write_index_group(f, tables, summary, attrs, path);
        close_file(f, path);
      });
}

void write_index_file(const OutputRequest& out, const std::string& store_path,
                      const std::vector<Table>& tables, const IndexSummary& summary,
                      const IndexAttributes& attrs) {
  h5::init();
  OutputRequest req = out;
  req.inputs.push_back(store_path);
  Hdf5Output tmp(req);
  {
    Hid fapl = h5::file_access(false, MPI_COMM_SELF, tmp.path());
    Hid f(H5Fcreate(tmp.path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
    if (!f.valid()) h5::fail("creating the index file", out.path);
    h5::attr(f, "format", kIndexFileFormat, out.path);
    h5::attr(f, "store", store_path, out.path);
    write_index_group(f, tables, summary, attrs, out.path);
    close_file(f, out.path);
  }
  tmp.commit();
}

bool has_index(const std::string& path) {
  Hid f = open_store(path, false);
  if (!h5::exists(f, kIndexGroup)) return false;
  Hid g = h5::open_group(f, kIndexGroup, path);
  return h5::has_attr(g, "complete") && h5::attr_int(g, "complete", path) == 1;
}

std::vector<Table> read_index(const std::string& path) {
  Hid f = open_store(path, false);
  if (!h5::exists(f, kIndexGroup))
    throw InputError("store '" + path + "' has no index (run rodperc index " + path + ")");
  Hid g = h5::open_group(f, kIndexGroup, path);
  if (!h5::has_attr(g, "complete"))
    throw InputError("store '" + path + "': its /index is incomplete");
  std::vector<Table> out;
  for (const std::string& n : split(h5::attr_string(g, "tables", path)))
    out.push_back(read_table(g, n, path));
  return out;
}

std::string index_attr_string(const std::string& path, const std::string& name) {
  Hid f = open_store(path, false);
  if (!h5::exists(f, kIndexGroup)) return "";
  Hid g = h5::open_group(f, kIndexGroup, path);
  return h5::has_attr(g, name) ? h5::attr_string(g, name, path) : "";
}

double index_attr_number(const std::string& path, const std::string& name) {
  Hid f = open_store(path, false);
  if (!h5::exists(f, kIndexGroup)) return std::numeric_limits<double>::quiet_NaN();
  Hid g = h5::open_group(f, kIndexGroup, path);
  return h5::has_attr(g, name) ? h5::attr_double(g, name, path)
                               : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace rodperc::store
