#include "store/store.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "bed/bed_stats.hpp"
#include "core/error.hpp"
#include "store/bed_group.hpp"
#include "store/h5.hpp"
#include "store/store_file.hpp"

namespace rodperc::store {

using h5::Hid;

// ---- StoreWriter ----
StoreWriter::StoreWriter(std::unique_ptr<StoreFile> f) : f_(std::move(f)) {}
StoreWriter::StoreWriter(StoreWriter&&) noexcept = default;
StoreWriter& StoreWriter::operator=(StoreWriter&&) noexcept = default;
StoreWriter::~StoreWriter() = default;

StoreWriter StoreWriter::create(const std::string& path, const StoreLayoutSpec& spec,
                                MPI_Comm comm) {
  auto f = std::make_unique<StoreFile>();
  f->create(path, spec, comm);
  return StoreWriter(std::move(f));
}

StoreWriter StoreWriter::open(const std::string& path, MPI_Comm comm) {
  auto f = std::make_unique<StoreFile>();
  f->open(path, true, comm);
  return StoreWriter(std::move(f));
}

const StoreInfo& StoreWriter::info() const { return f_->info; }
void StoreWriter::begin_task(int row) { f_->begin_task(row); }
void StoreWriter::write_task(int row, const TaskResult& r, int rank) {
  f_->write_task(row, r, rank);
}
void StoreWriter::mark_failed(int row, const std::string& reason, int rank) {
  f_->mark_failed(row, reason, rank);
}
TaskStatus StoreWriter::verify_task(int row) { return f_->verify(row); }
void StoreWriter::write_rods(int row, int rod_begin, const TaskResult& block, int rank) {
  f_->write_rods(row, rod_begin, block, rank);
}
std::vector<char> StoreWriter::verify_rods(int row) { return f_->verify_rods(row); }
TaskResult StoreWriter::read_rods(int row) {
  TaskResult r;
  const std::vector<char> ok = f_->verify_rods(row, &r);
  const auto missing = std::count(ok.begin(), ok.end(), 0);
  const TaskLayout& t = f_->info.tasks[static_cast<std::size_t>(row)];
  if (missing > 0)
    throw RuntimeFailure("store '" + f_->path + "', task row " + std::to_string(row) + " (id " +
                         t.id + "): " + std::to_string(missing) + " of its " +
                         std::to_string(t.n_rods) +
                         " rods are not written (or do not match their checksum)");
  r.input = t.input;
  r.geometry = t.geometry;
  r.bed_id = t.bed_id;
  return r;
}
void StoreWriter::write_task_rows(int row, const TaskResult& r, int rank) {
  f_->write_task(row, r, rank, false);
}

void StoreWriter::write_bed(int b, const Bed& bed, const BedStats& stats) {
  f_->require_writable();
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index " + std::to_string(b) + " is outside the store's beds");
  detail::write_bed_group(f_->beds_group, f_->info.beds[b], bed, stats, f_->path);
}
TaskStatus StoreWriter::verify_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index out of range");
  return detail::verify_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}

void StoreWriter::flush() {
  h5::check_status(H5Fflush(f_->file, H5F_SCOPE_GLOBAL), "flushing", f_->path);
}
void StoreWriter::close() { f_->close(); }

// ---- StoreReader ----
StoreReader::StoreReader(const std::string& path) : f_(std::make_unique<StoreFile>()) {
  f_->open(path, false, MPI_COMM_SELF);
}
StoreReader::StoreReader(StoreReader&&) noexcept = default;
StoreReader::~StoreReader() = default;
const StoreInfo& StoreReader::info() const { return f_->info; }
TaskStatus StoreReader::verify_task(int row) { return f_->verify(row); }
std::vector<TaskStatus> StoreReader::verify_all() {
  std::vector<TaskStatus> v;
  for (std::size_t i = 0; i < f_->info.tasks.size(); ++i)
    v.push_back(f_->verify(static_cast<int>(i)));
  return v;
}
TaskResult StoreReader::read_task(int row) { return f_->read_task(row); }
std::vector<char> StoreReader::verify_rods(int row) { return f_->verify_rods(row); }
std::vector<std::int32_t> StoreReader::attempts() {
  return h5::read_all<std::int32_t>(f_->file, "tasks/attempts", f_->path);
}
std::vector<std::int32_t> StoreReader::ranks() {
  return h5::read_all<std::int32_t>(f_->file, "tasks/rank", f_->path);
}

TaskStatus StoreReader::verify_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index out of range");
  return detail::verify_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
Bed StoreReader::read_bed(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index out of range");
  return detail::read_bed_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
BedStats StoreReader::read_bed_stats(int b) {
  if (b < 0 || b >= static_cast<int>(f_->info.beds.size()))
    throw InputError("bed index out of range");
  return detail::read_bed_stats_group(f_->beds_group, f_->info.beds[b].id, f_->path);
}
std::string StoreReader::meta(const std::string& name) {
  if (!h5::exists(f_->file, "meta/" + name)) return "";
  Hid d = h5::open_dataset(f_->file, "meta/" + name, f_->path);
  Hid t(h5::check(H5Dget_type(d), "H5Dget_type", f_->path));
  const std::size_t w = H5Tget_size(t);
  std::vector<char> buf(w, '\0');
  Hid mt = h5::string_type(w);
  h5::check_status(H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()),
                   "reading /meta/" + name, f_->path);
  return h5::unpack_string(buf.data(), w);
}

}  // namespace rodperc::store
