// The file engine, creation and opening (store_file.hpp): the whole layout of a store written
// at creation (root attributes, the task table, every result dataset, the beds' groups, the
// meta text), and the task table read back on opening.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "store/bed_group.hpp"
#include "store/store_file.hpp"

namespace rodperc::store {

using h5::Hid;
using namespace schema;

namespace {

bool use_parallel(MPI_Comm comm) {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  if (!init || fin) return false;
  if (comm == MPI_COMM_NULL) return false;
  int size = 1;
  MPI_Comm_size(comm, &size);
  return size > 1;
}

int rank_of(MPI_Comm comm, bool parallel) {
  if (!parallel) return 0;
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

}  // namespace

void StoreFile::create(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm) {
  create_file(p, spec, comm);
  write_root_attributes();
  const std::string& F = path;
  Hid g_tasks = h5::create_group(file, "tasks", F);
  Hid g_rods = h5::create_group(file, "rods", F);
  h5::create_group(file, "traj", F);
  h5::create_group(file, "perc", F);
  h5::create_group(file, "contacts", F);
  h5::create_group(file, "trace", F);
  beds_group = h5::create_group(file, "beds", F);
  Hid g_meta = h5::create_group(file, "meta", F);
  // Every dataset is created on every rank (creation is collective in parallel HDF5); only
  // rank 0 writes their first contents.
  const std::vector<Hid> columns = create_task_table(g_tasks);
  create_result_datasets();
  const RodIndexDatasets rods = create_rod_datasets(g_rods);
  const Hid bed_ids = create_bed_groups();
  const std::vector<std::pair<Hid, std::string>> metas = create_meta(g_meta, spec.meta);
  if (rank == 0) {
    write_task_columns(columns);
    write_pending_state();
    write_rod_index(rods);
    write_bed_ids(bed_ids);
    write_pending_beds();
    write_meta(metas);
  }
  h5::check_status(H5Fflush(file, H5F_SCOPE_GLOBAL), "flushing after creation", F);
}

void StoreFile::create_file(const std::string& p, const StoreLayoutSpec& spec, MPI_Comm comm) {
  h5::init();
  path = p;
  info = plan_layout(spec);
  info.path = p;
  parallel = use_parallel(comm);
  rank = rank_of(comm, parallel);
  writable = true;
  Hid fapl = h5::file_access(parallel, comm, path);
  file = Hid(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  if (!file.valid()) {
    const std::string why = h5::last_error();
    throw InputError("cannot create store '" + path + "'" + (why.empty() ? "" : ": " + why) +
                     " (is the directory writable?)");
  }
}

void StoreFile::write_root_attributes() {
  const std::string& F = path;
  h5::attr(file, "format", kStoreFormat, F);
  h5::attr(file, "format_version", kStoreFormatVersion, F);
  h5::attr(file, "code_version", kCodeVersion, F);
  h5::attr(file, "kind", info.kind, F);
  h5::attr(file, "n_tasks", static_cast<std::int64_t>(info.tasks.size()), F);
  h5::attr(file, "n_beds", static_cast<std::int64_t>(info.beds.size()), F);
  h5::attr(file, "n_rods_total", info.n_rods_total, F);
  h5::attr(file, "max_samples", info.max_samples, F);
  h5::attr(file, "contact_capacity_total", info.contact_capacity_total, F);
  h5::attr(file, "n_trace_total", info.n_trace_total, F);
  detail::write_material_attrs(file, info.material, F);
  h5::attr(file, "unit_length", "d_L (bed sphere diameter, attribute d_L_cm)", F);
  h5::attr(file, "unit_time", "T = sqrt(d_L / g) (attribute T_s)", F);
  h5::attr(file, "unit_velocity", "V = sqrt(g d_L) (attribute V_cm_s)", F);
  h5::attr(file, "unit_mass", "m_L = rho pi d_L^3 / 6 (attribute m_L_g)", F);
  h5::attr(file, "unit_angle", "deg", F);
  h5::attr(file, "completion_magic", static_cast<std::int64_t>(detail::kRecordMagic), F);
  h5::attr(file, "checksum",
           "XXH64 (seed 0) of the task id, the record state (u64 LE) and the bytes of every hashed "
           "dataset slice of the task, in the order of docs/store_layout.md",
           F);
  h5::attr(file, "layout_doc", "docs/store_layout.md of rodperc", F);
}

std::vector<Hid> StoreFile::create_task_table(hid_t g_tasks) {
  const std::string& F = path;
  const hsize_t ntasks = info.tasks.size();
  std::vector<Hid> col_dsets;
  for (const Column& c : table_columns()) {
    TypePair tp = types_of(c.ty, c.strw);
    col_dsets.push_back(h5::create_dataset(g_tasks, c.name, tp.file, {ntasks}, c.units, c.desc, F));
  }
  attempts = h5::create_dataset(g_tasks, "attempts", H5T_STD_I32LE, {ntasks}, "1",
                                "times a worker started the task (not covered by the checksum)", F);
  rank_dset = h5::create_dataset(g_tasks, "rank", H5T_STD_I32LE, {ntasks}, "1",
                                 "MPI rank that wrote the result (not covered by the checksum)", F);
  completion =
      h5::create_dataset(g_tasks, "completion", H5T_STD_U64LE, {ntasks, 4}, "1",
                         "completion record [magic, checksum, state (1 done, 2 failed with data, 3 "
                         "failed without data), bytes hashed]; all 0: pending",
                         F);
  return col_dsets;
}

void StoreFile::create_result_datasets() {
  const std::string& F = path;
  for (const Field& f : result_fields()) {
    TypePair tp = types_of(f.ty, f.strw);
    std::vector<hsize_t> dims;
    switch (f.span) {
      case Span::Task:
        dims = {static_cast<hsize_t>(info.tasks.size())};
        break;
      case Span::Rod:
      case Span::Traj:
        dims = {static_cast<hsize_t>(info.n_rods_total)};
        break;
      case Span::Contact:
        dims = {static_cast<hsize_t>(info.contact_capacity_total)};
        break;
      case Span::Trace:
        dims = {static_cast<hsize_t>(info.n_trace_total)};
        break;
    }
    if (two_d(f)) dims.push_back(width(f));
    Hid d = h5::create_dataset(file, f.path, tp.file, dims, f.units, f.desc, F);
    write_bin_edges(d, f);
    field_dsets.push_back(std::move(d));
  }
}

void StoreFile::write_bin_edges(hid_t d, const Field& f) const {
  std::vector<double> e;
  if (f.path == "perc/theta_hist" || f.path == "perc/vz_sum_by_theta_V") {
    for (int i = 0; i <= kThetaBins; ++i) e.push_back(90.0 * i / kThetaBins);
  } else if (f.path == "perc/contact_angle_hist") {
    for (int i = 0; i <= kContactAngleBins; ++i) e.push_back(180.0 * i / kContactAngleBins);
  } else {
    return;
  }
  h5::attr(d, "bin_edges_deg", e, path);
}

StoreFile::RodIndexDatasets StoreFile::create_rod_datasets(hid_t g_rods) {
  const std::string& F = path;
  const hsize_t n = static_cast<hsize_t>(info.n_rods_total);
  RodIndexDatasets r;
  r.task_row = h5::create_dataset(g_rods, "task_row", H5T_STD_I32LE, {n}, "1",
                                  "row of /tasks of each rod", F);
  r.rod = h5::create_dataset(g_rods, "rod", H5T_STD_I32LE, {n}, "1",
                             "index of the rod within its task (its random stream)", F);
  rod_checksum = h5::create_dataset(
      g_rods, "checksum", H5T_STD_U64LE, {n}, "1",
      "XXH64 of the rod's results (its rows of every per-rod dataset, the task id and the rod "
      "index; never 0); 0: not written. Not covered by the task checksum",
      F);
  return r;
}

Hid StoreFile::create_bed_groups() {
  const std::string& F = path;
  Hid ids_type = h5::string_type(kIdWidth);
  Hid ids =
      h5::create_dataset(beds_group, "ids", ids_type, {static_cast<hsize_t>(info.beds.size())}, "",
                         "bed ids; bed b lives in /beds/<ids[b]>", F);
  for (const BedSlot& b : info.beds) detail::create_bed_group(beds_group, b, F);
  return ids;
}

std::vector<std::pair<Hid, std::string>> StoreFile::create_meta(
    hid_t g_meta, const std::map<std::string, std::string>& meta) {
  const std::string& F = path;
  std::vector<std::pair<Hid, std::string>> metas;
  for (const auto& [name, text] : meta) {
    if (name.empty() || name.find('/') != std::string::npos)
      throw InputError("meta name '" + name + "' is invalid");
    Hid st = h5::string_type(text.size());
    Hid space(h5::check(H5Screate(H5S_SCALAR), "H5Screate", F));
    Hid dcpl = h5::dataset_create_plist(F);
    Hid d(h5::check(H5Dcreate2(g_meta, name.c_str(), st, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                    "creating /meta/" + name, F));
    metas.emplace_back(std::move(d), text);
  }
  return metas;
}

void StoreFile::write_task_columns(const std::vector<Hid>& columns) {
  const std::string& F = path;
  const std::size_t nt = info.tasks.size();
  if (nt == 0) return;
  const auto& cols = table_columns();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const std::size_t es = elem_size(cols[c].ty, cols[c].strw);
    std::vector<unsigned char> buf(es * nt, 0);
    for (std::size_t i = 0; i < nt; ++i) cols[c].get(info.tasks[i], buf.data() + es * i);
    TypePair tp = types_of(cols[c].ty, cols[c].strw);
    h5::check_status(H5Dwrite(columns[c], tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                     "writing /tasks/" + cols[c].name, F);
  }
}

void StoreFile::write_pending_state() {
  const std::string& F = path;
  const std::size_t nt = info.tasks.size();
  if (nt == 0) return;
  const std::vector<std::int32_t> zeros(nt, 0), minus(nt, -1);
  const std::vector<std::uint64_t> rec(4 * nt, 0);
  h5::check_status(
      H5Dwrite(attempts, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data()),
      "writing /tasks/attempts", F);
  h5::check_status(
      H5Dwrite(rank_dset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, minus.data()),
      "writing /tasks/rank", F);
  h5::check_status(
      H5Dwrite(completion, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data()),
      "writing /tasks/completion", F);
  // Per-task result columns start as zeros (status 0 = pending).
  const auto& fields = result_fields();
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (fields[fi].span != Span::Task) continue;
    const std::size_t es = elem_size(fields[fi].ty, fields[fi].strw);
    std::vector<unsigned char> buf(es * nt * static_cast<std::size_t>(fields[fi].width), 0);
    TypePair tp = types_of(fields[fi].ty, fields[fi].strw);
    h5::check_status(H5Dwrite(field_dsets[fi], tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                     "writing /" + fields[fi].path, F);
  }
}

void StoreFile::write_pending_beds() {
  const std::uint64_t z[4] = {0, 0, 0, 0};
  for (const BedSlot& b : info.beds) {
    Hid g = h5::open_group(beds_group, b.id, path);
    Hid rec = h5::open_dataset(g, "completion", path);
    h5::write_slab(rec, H5T_NATIVE_UINT64, {0}, {4}, z, path);
  }
}

void StoreFile::write_rod_index(const RodIndexDatasets& rods) {
  const std::string& F = path;
  if (info.n_rods_total <= 0) return;
  std::vector<std::int32_t> tr, ri;
  tr.reserve(static_cast<std::size_t>(info.n_rods_total));
  ri.reserve(static_cast<std::size_t>(info.n_rods_total));
  for (std::size_t i = 0; i < info.tasks.size(); ++i)
    for (int k = 0; k < info.tasks[i].n_rods; ++k) {
      tr.push_back(static_cast<std::int32_t>(i));
      ri.push_back(k);
    }
  h5::check_status(
      H5Dwrite(rods.task_row, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, tr.data()),
      "writing /rods/task_row", F);
  h5::check_status(H5Dwrite(rods.rod, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ri.data()),
                   "writing /rods/rod", F);
  const std::vector<std::uint64_t> none(static_cast<std::size_t>(info.n_rods_total), 0);
  h5::check_status(
      H5Dwrite(rod_checksum, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, none.data()),
      "writing /rods/checksum", F);
}

void StoreFile::write_bed_ids(hid_t ids) {
  if (info.beds.empty()) return;
  std::vector<std::string> bed_ids;
  for (const BedSlot& b : info.beds) bed_ids.push_back(b.id);
  Hid ids_type = h5::string_type(kIdWidth);
  auto buf = h5::pack_strings(bed_ids, kIdWidth, "bed id");
  h5::check_status(H5Dwrite(ids, ids_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                   "writing /beds/ids", path);
}

void StoreFile::write_meta(const std::vector<std::pair<Hid, std::string>>& metas) {
  for (const auto& [d, text] : metas) {
    Hid st = h5::string_type(text.size());
    std::string buf = text.empty() ? std::string(1, '\0') : text;
    h5::check_status(H5Dwrite(d, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "writing /meta",
                     path);
  }
}

void StoreFile::open(const std::string& p, bool write, MPI_Comm comm) {
  h5::init();
  path = p;
  info.path = p;
  parallel = write && use_parallel(comm);
  rank = rank_of(comm, parallel);
  writable = write;
  {
    // Refuse anything that is not HDF5 with a clear message before HDF5 tries.
    // A missing store (or a directory) is bad input, exit 2; an unreadable one a failure.
    struct stat sb {};
    if (::stat(path.c_str(), &sb) != 0 && errno == ENOENT)
      throw InputError("store '" + path + "' does not exist");
    if (S_ISDIR(sb.st_mode))
      throw InputError("store '" + path + "' is a directory, not a store file");
    FILE* fp = std::fopen(path.c_str(), "rb");
    if (!fp) throw RuntimeFailure("cannot open store '" + path + "': " + std::strerror(errno));
    std::fclose(fp);
  }
  if (!h5::is_hdf5_file(path))
    throw InputError("'" + path + "' is not an HDF5 file (not a rodperc store)");
  Hid fapl = h5::file_access(parallel, comm, path);
  file = Hid(H5Fopen(path.c_str(), write ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl));
  if (!file.valid())
    h5::fail(std::string("opening the store") + (write ? " for writing" : ""), path);
  read_info();
  open_datasets();
}

void StoreFile::read_info() {
  const std::string& F = path;
  {
    // Any other file, including one whose `format` attribute is not a string (h5py writes
    // numbers and arrays as readily as text), is simply not a store.
    std::string fmt;
    try {
      if (h5::has_attr(file, "format")) fmt = h5::attr_string(file, "format", F);
    } catch (const std::exception&) {
      fmt = "(not a string)";
    }
    if (fmt != kStoreFormat)
      throw InputError("'" + path + "' is not a rodperc store" +
                       (fmt.empty() ? "" : " (its format attribute is '" + fmt + "')"));
  }
  info.format = kStoreFormat;
  info.format_version = static_cast<int>(h5::attr_int(file, "format_version", F));
  info.code_version = h5::attr_string(file, "code_version", F);
  if (info.format_version != kStoreFormatVersion)
    throw InputError("store '" + path + "' has format version " +
                     std::to_string(info.format_version) + " (written by rodperc " +
                     info.code_version + "); this rodperc reads version " +
                     std::to_string(kStoreFormatVersion));
  info.kind = h5::attr_string(file, "kind", F);
  info.material = detail::read_material_attrs(file, F);
  info.n_rods_total = h5::attr_int(file, "n_rods_total", F);
  info.max_samples = static_cast<int>(h5::attr_int(file, "max_samples", F));
  info.contact_capacity_total = h5::attr_int(file, "contact_capacity_total", F);
  info.n_trace_total = h5::attr_int(file, "n_trace_total", F);
  const std::int64_t nt = h5::attr_int(file, "n_tasks", F);
  Hid g_tasks = h5::open_group(file, "tasks", F);
  info.tasks.assign(static_cast<std::size_t>(nt), TaskLayout{});
  for (TaskLayout& t : info.tasks) t.input.material = info.material;
  for (const Column& c : table_columns()) {
    if (c.absent_is_default && !h5::exists(g_tasks, c.name)) continue;
    Hid d = h5::open_dataset(g_tasks, c.name, F);
    const std::size_t es = elem_size(c.ty, c.strw);
    std::vector<unsigned char> buf(es * static_cast<std::size_t>(nt));
    TypePair tp = types_of(c.ty, c.strw);
    if (nt)
      h5::check_status(H5Dread(d, tp.mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                       "reading /tasks/" + c.name, F);
    for (std::size_t i = 0; i < static_cast<std::size_t>(nt); ++i)
      c.set(info.tasks[i], buf.data() + es * i);
  }
  for (TaskLayout& t : info.tasks) {
    // Scalars as stored; the constituent offsets follow from (R, A, n).
    const RodGeometry g =
        RodGeometry::from_A(t.input.size_ratio, t.input.A, t.input.n, info.material,
                            t.input.run.dt_fraction, t.input.run.mass_model(), t.input.run.contact);
    t.geometry.size_ratio = g.size_ratio;
    t.geometry.A = g.A;
    t.geometry.n = g.n;
    t.geometry.Lstar = g.Lstar;
    t.geometry.offsets_d_L = g.offsets_d_L;
    t.n_rods = t.input.run.n_rods;
  }
  beds_group = h5::open_group(file, "beds", F);
  for (const std::string& id : h5::read_strings(beds_group, "ids", F))
    info.beds.push_back(detail::read_bed_slot(beds_group, id, F));
}

void StoreFile::open_datasets() {
  for (const Field& f : result_fields())
    field_dsets.push_back(h5::open_dataset(file, f.path, path));
  completion = h5::open_dataset(file, "tasks/completion", path);
  attempts = h5::open_dataset(file, "tasks/attempts", path);
  rank_dset = h5::open_dataset(file, "tasks/rank", path);
  rod_checksum = h5::open_dataset(file, "rods/checksum", path);
}

}  // namespace rodperc::store
