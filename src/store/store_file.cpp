// The file engine, one task's rows (store_file.hpp): pack a result into one buffer per schema
// field, digest it, write data then the completion record; verify and read back.
#include "store/store_file.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "dem/percolation_run.hpp"
#include "store/hash64.hpp"

namespace rodperc::store {

using h5::Hid;
using namespace schema;

TypePair types_of(Ty t, std::size_t strw) {
  TypePair p;
  switch (t) {
    case Ty::F64:
      p.file = H5T_IEEE_F64LE;
      p.mem = H5T_NATIVE_DOUBLE;
      break;
    case Ty::F32:
      p.file = H5T_IEEE_F32LE;
      p.mem = H5T_NATIVE_FLOAT;
      break;
    case Ty::I64:
      p.file = H5T_STD_I64LE;
      p.mem = H5T_NATIVE_INT64;
      break;
    case Ty::U64:
      p.file = H5T_STD_U64LE;
      p.mem = H5T_NATIVE_UINT64;
      break;
    case Ty::I32:
      p.file = H5T_STD_I32LE;
      p.mem = H5T_NATIVE_INT32;
      break;
    case Ty::U8:
      p.file = H5T_STD_U8LE;
      p.mem = H5T_NATIVE_UINT8;
      break;
    case Ty::I8:
      p.file = H5T_STD_I8LE;
      p.mem = H5T_NATIVE_INT8;
      break;
    case Ty::Str:
      p.owned = h5::string_type(strw);
      p.file = p.mem = p.owned.get();
      break;
  }
  return p;
}

StoreFile::~StoreFile() {
  try {
    close();
  } catch (...) {
  }
}

void StoreFile::close() {
  if (!file.valid()) return;
  herr_t bad = 0;
  std::string first = "";
  auto note = [&](herr_t st, const char* what) {
    if (st < 0 && bad == 0) {
      bad = st;
      first = what;
    }
  };
  if (writable && !parallel) note(H5Fflush(file, H5F_SCOPE_LOCAL), "flushing");
  for (Hid& d : field_dsets) note(H5Dclose(d.release()), "closing a dataset");
  field_dsets.clear();
  for (Hid* d : {&completion, &attempts, &rank_dset, &rod_checksum})
    if (d->valid()) note(H5Dclose(d->release()), "closing a dataset");
  if (beds_group.valid()) note(H5Gclose(beds_group.release()), "closing /beds");
  note(H5Fclose(file.release()), "closing the file");
  if (bad < 0) h5::fail(first, path);
}

namespace {
std::int64_t contact_slot(const TaskLayout& t) {
  return t.n_rods > 0 ? t.contact_capacity / t.n_rods : 0;
}
// Traced rods among rods [rb, re) of the task: those with index < n_trace.
hsize_t traced_in(const TaskLayout& t, int rb, int re) {
  return static_cast<hsize_t>(std::clamp(std::min(t.n_trace, re) - rb, 0, re - rb));
}
}  // namespace

hsize_t StoreFile::rows_in(const Field& f, const TaskLayout& t, int rb, int re) const {
  switch (f.span) {
    case Span::Task:
      return 1;
    case Span::Rod:
    case Span::Traj:
      return static_cast<hsize_t>(re - rb);
    case Span::Contact:
      return static_cast<hsize_t>(static_cast<std::int64_t>(re - rb) * contact_slot(t));
    case Span::Trace:
      return traced_in(t, rb, re);
  }
  return 0;
}
hsize_t StoreFile::rows(const Field& f, const TaskLayout& t) const {
  return rows_in(f, t, 0, t.n_rods);
}
hsize_t StoreFile::width(const Field& f) const {
  return per_sample(f) ? static_cast<hsize_t>(info.max_samples) : static_cast<hsize_t>(f.width);
}
hsize_t StoreFile::first_in(const Field& f, int row, const TaskLayout& t, int rb) const {
  switch (f.span) {
    case Span::Task:
      return static_cast<hsize_t>(row);
    case Span::Rod:
    case Span::Traj:
      return static_cast<hsize_t>(t.rod_offset + rb);
    case Span::Contact:
      return static_cast<hsize_t>(t.contact_offset + rb * contact_slot(t));
    case Span::Trace:
      return static_cast<hsize_t>(t.trace_offset + rb);
  }
  return 0;
}
bool StoreFile::two_d(const Field& f) const {
  return per_sample(f) || f.width > 1 || f.span == Span::Contact;
}

void StoreFile::slab_in(bool write, std::size_t fi, int row, int rb, int re, void* buf) {
  const Field& f = result_fields()[fi];
  const TaskLayout& t = info.tasks[row];
  const TypePair tp = types_of(f.ty, f.strw);
  std::vector<hsize_t> start{first_in(f, row, t, rb)}, count{rows_in(f, t, rb, re)};
  if (two_d(f)) {
    start.push_back(0);
    count.push_back(width(f));
  }
  if (write)
    h5::write_slab(field_dsets[fi], tp.mem, start, count, buf, path);
  else
    h5::read_slab(field_dsets[fi], tp.mem, start, count, buf, path);
}
void StoreFile::slab(bool write, std::size_t fi, int row, void* buf) {
  slab_in(write, fi, row, 0, info.tasks[row].n_rods, buf);
}

std::size_t StoreFile::buffer_bytes_in(std::size_t fi, const TaskLayout& t, int rb, int re) const {
  const Field& f = result_fields()[fi];
  return static_cast<std::size_t>(rows_in(f, t, rb, re) * width(f)) * elem_size(f.ty, f.strw);
}
std::size_t StoreFile::buffer_bytes(std::size_t fi, const TaskLayout& t) const {
  return buffer_bytes_in(fi, t, 0, t.n_rods);
}

std::array<std::uint64_t, 4> StoreFile::read_record(hid_t dset, hsize_t row) {
  std::array<std::uint64_t, 4> r{};
  h5::read_slab(dset, H5T_NATIVE_UINT64, {row, 0}, {1, 4}, r.data(), path);
  return r;
}
void StoreFile::write_record(hid_t dset, hsize_t row, const std::array<std::uint64_t, 4>& r) {
  h5::write_slab(dset, H5T_NATIVE_UINT64, {row, 0}, {1, 4}, r.data(), path);
}

void StoreFile::require_row(int row) const {
  if (row < 0 || row >= static_cast<int>(info.tasks.size()))
    throw InputError("task row " + std::to_string(row) + " is outside the store's " +
                     std::to_string(info.tasks.size()) + " tasks ('" + path + "')");
}
void StoreFile::require_writable() const {
  if (!writable) throw RuntimeFailure("store '" + path + "' is open read-only");
}

void StoreFile::pack_rods(int row, int rb, int re, const TaskResult& r,
                          std::vector<std::vector<unsigned char>>& bufs) const {
  const TaskLayout& t = info.tasks[row];
  const auto& fields = result_fields();
  const int n = re - rb;
  const int rods_done = static_cast<int>(r.rods.size());
  const std::size_t cs = static_cast<std::size_t>(contact_slot(t));
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    const Field& f = fields[fi];
    if (f.span == Span::Task) continue;
    auto& b = bufs[fi];
    b.assign(buffer_bytes_in(fi, t, rb, re), 0);
    const std::size_t es = elem_size(f.ty, f.strw);
    switch (f.span) {
      case Span::Task:
        break;
      case Span::Rod: {
        const std::size_t rowb = es * static_cast<std::size_t>(f.width);
        for (int i = 0; i < n; ++i) {
          if (i < rods_done)
            f.get_rod(r.rods[i], b.data() + rowb * i);
          else
            pad(b.data() + rowb * i, static_cast<std::size_t>(f.width), f.ty);
        }
        break;
      }
      case Span::Traj:
      case Span::Trace: {
        const std::vector<float>& src = sample_array(r, f);
        const std::size_t w = static_cast<std::size_t>(info.max_samples),
                          ns = static_cast<std::size_t>(t.n_samples);
        for (std::size_t i = 0; i < static_cast<std::size_t>(rows_in(f, t, rb, re)); ++i) {
          unsigned char* dst = b.data() + 4 * w * i;
          std::memcpy(dst, src.data() + ns * i, 4 * ns);
          pad(dst + 4 * ns, w - ns, Ty::F32);
        }
        break;
      }
      case Span::Contact: {
        // Rod i's points fill the first rows of its slot of cs rows; NaN after.
        pad(b.data(), cs * 3 * static_cast<std::size_t>(n), Ty::F32);
        std::size_t at = 0;  // into r.contact_points (rod order)
        for (int i = 0; i < n && i < rods_done; ++i) {
          const std::size_t k = static_cast<std::size_t>(r.rods[i].contact_count) * 3;
          std::memcpy(b.data() + 4 * 3 * cs * static_cast<std::size_t>(i),
                      r.contact_points.data() + at, 4 * k);
          at += k;
        }
        break;
      }
    }
  }
}

std::vector<std::vector<unsigned char>> StoreFile::pack(int row, const TaskResult& r) const {
  const TaskLayout& t = info.tasks[row];
  const auto& fields = result_fields();
  std::vector<std::vector<unsigned char>> bufs(fields.size());
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (fields[fi].span != Span::Task) continue;
    bufs[fi].assign(buffer_bytes(fi, t), 0);
    fields[fi].get_task(r, bufs[fi].data());
  }
  pack_rods(row, 0, t.n_rods, r, bufs);
  return bufs;
}

std::vector<std::uint64_t> StoreFile::rod_digests(
    int row, int rb, int re, const std::vector<std::vector<unsigned char>>& bufs) const {
  const TaskLayout& t = info.tasks[row];
  const auto& fields = result_fields();
  const std::size_t w = 4 * static_cast<std::size_t>(info.max_samples),
                    k = 4 * static_cast<std::size_t>(t.n_samples);
  const std::size_t cs = static_cast<std::size_t>(contact_slot(t));
  std::vector<std::uint64_t> out;
  for (int rod = rb; rod < re; ++rod) {
    const std::size_t i = static_cast<std::size_t>(rod - rb);
    Hash64 h;
    h.add(t.id.data(), t.id.size());
    h.add_u64(static_cast<std::uint64_t>(rod));
    for (std::size_t fi = 0; fi < fields.size(); ++fi) {
      const Field& f = fields[fi];
      if (!f.hashed || f.span == Span::Task) continue;
      const std::size_t es = elem_size(f.ty, f.strw);
      if (f.span == Span::Rod) {
        const std::size_t rowb = es * static_cast<std::size_t>(f.width);
        h.add(bufs[fi].data() + rowb * i, rowb);
      } else if (f.span == Span::Traj || (f.span == Span::Trace && rod < t.n_trace)) {
        h.add(bufs[fi].data() + w * i, k);
      } else if (f.span == Span::Contact) {
        h.add(bufs[fi].data() + 12 * cs * i, 12 * cs);
      }
    }
    const std::uint64_t d = h.digest();
    out.push_back(d == 0 ? 1 : d);  // 0 means "not written"
  }
  return out;
}

void StoreFile::write_rod_checksums(int row, int rb, const std::vector<std::uint64_t>& sums) {
  const hsize_t at = static_cast<hsize_t>(info.tasks[row].rod_offset + rb);
  h5::write_slab(rod_checksum, H5T_NATIVE_UINT64, {at}, {static_cast<hsize_t>(sums.size())},
                 sums.data(), path);
}

void StoreFile::check_result(int row, const TaskResult& r, int rb, int re) const {
  const TaskLayout& t = info.tasks[row];
  if (re < 0) re = t.n_rods;
  auto bad = [&](const std::string& what) {
    throw RuntimeFailure("store '" + path + "', task row " + std::to_string(row) + " (id " + t.id +
                         "): " + what);
  };
  if (r.status != "done" && r.status != "failed")
    bad("result status '" + r.status + "' is neither done nor failed");
  if (r.input.size_ratio != t.input.size_ratio || r.input.A != t.input.A ||
      r.input.seed != t.input.seed || r.input.n != t.input.n ||
      r.input.run.n_rods != t.input.run.n_rods)
    bad("the result is for another task (R, A, n, seed or rods differ)");
  if (rb < 0 || rb >= re || re > t.n_rods)
    bad("rod range [" + std::to_string(rb) + ", " + std::to_string(re) + ") is outside [0, " +
        std::to_string(t.n_rods) + ")");
  if (static_cast<int>(r.rods.size()) > re - rb)
    bad("more rods in the result than the layout holds");
  if (r.n_samples != t.n_samples)
    bad("the result has " + std::to_string(r.n_samples) + " samples per rod, the layout " +
        std::to_string(t.n_samples));
  const std::size_t want =
      static_cast<std::size_t>(re - rb) * static_cast<std::size_t>(t.n_samples);
  if (r.traj_z_d_L.size() != want || r.traj_theta_deg.size() != want || r.traj_vz_V.size() != want)
    bad("trajectory arrays are not rods x samples of the rod range");
  const int traced = static_cast<int>(traced_in(t, rb, re));
  if (r.n_trace != traced)
    bad("the result traces " + std::to_string(r.n_trace) + " rods, the layout " +
        std::to_string(traced));
  const std::size_t want_trace =
      static_cast<std::size_t>(traced) * static_cast<std::size_t>(t.n_samples);
  for (const auto* v : {&r.trace_x_d_L, &r.trace_y_d_L, &r.trace_ux, &r.trace_uy, &r.trace_uz})
    if (v->size() != want_trace) bad("full-trajectory arrays are not traced rods x samples");
  std::size_t points = 0;
  for (const RodResult& rod : r.rods) {
    if (rod.contact_count < 0 || rod.contact_count > contact_slot(t))
      bad("a rod has " + std::to_string(rod.contact_count) + " contact points, its slot " +
          std::to_string(contact_slot(t)));
    points += static_cast<std::size_t>(rod.contact_count);
  }
  if (r.contact_points.size() != 3 * points)
    bad("contact points do not add up to the rods' contact_count");
}

std::uint64_t StoreFile::digest(int row, std::uint64_t state,
                                const std::vector<std::vector<unsigned char>>& bufs,
                                const std::vector<bool>& use, std::uint64_t& bytes) const {
  Hash64 h;
  h.add(info.tasks[row].id.data(), info.tasks[row].id.size());
  h.add_u64(state);
  bytes = 0;
  const auto& fields = result_fields();
  const TaskLayout& t = info.tasks[row];
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (!fields[fi].hashed || !use[fi]) continue;
    if (per_sample(fields[fi])) {
      // The samples of each rod, not the padding up to the store's max_samples: the
      // checksum is then the same in every store holding the task.
      const std::size_t w = 4 * static_cast<std::size_t>(info.max_samples),
                        k = 4 * static_cast<std::size_t>(t.n_samples);
      const std::size_t nrow = static_cast<std::size_t>(rows(fields[fi], t));
      for (std::size_t i = 0; i < nrow; ++i) h.add(bufs[fi].data() + w * i, k);
      bytes += k * nrow;
      continue;
    }
    h.add(bufs[fi].data(), bufs[fi].size());
    bytes += bufs[fi].size();
  }
  return h.digest();
}

std::vector<bool> StoreFile::no_data_fields() {
  const auto& fields = result_fields();
  std::vector<bool> use(fields.size(), false);
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    const std::string& p = fields[fi].path;
    use[fi] = p == "tasks/status" || p == "tasks/failure_reason" || p == "tasks/code_version";
  }
  return use;
}

void StoreFile::write_rank(int row, int r) {
  const std::int32_t v = r;
  h5::write_slab(rank_dset, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &v, path);
}

void StoreFile::write_task(int row, const TaskResult& r, int rk, bool write_rod_rows) {
  require_writable();
  require_row(row);
  check_result(row, r);
  auto bufs = pack(row, r);
  const std::uint64_t state = r.status == "done" ? detail::kRecDone : detail::kRecFailedWithData;
  const std::vector<bool> all(bufs.size(), true);
  std::uint64_t bytes = 0;
  const std::uint64_t hash = digest(row, state, bufs, all, bytes);
  const TaskLayout& t = info.tasks[row];
  std::vector<std::uint64_t> sums = rod_digests(row, 0, t.n_rods, bufs);
  for (std::size_t i = r.rods.size(); i < sums.size(); ++i) sums[i] = 0;  // padding: no rod
  // 1. invalidate, 2. data (the rods' checksums last), 3. record.
  write_record(completion, static_cast<hsize_t>(row), {0, 0, 0, 0});
  write_rank(row, rk);
  for (std::size_t fi = 0; fi < bufs.size(); ++fi)
    if (write_rod_rows || result_fields()[fi].span == Span::Task)
      slab(true, fi, row, bufs[fi].data());
  if (write_rod_rows) write_rod_checksums(row, 0, sums);
  write_record(completion, static_cast<hsize_t>(row), {detail::kRecordMagic, hash, state, bytes});
}

void StoreFile::write_rods(int row, int rb, const TaskResult& r, int rk) {
  require_writable();
  require_row(row);
  const int re = rb + static_cast<int>(r.rods.size());
  check_result(row, r, rb, re);
  if (r.status != "done")
    throw RuntimeFailure("store '" + path + "': a failed block is not stored");
  const auto& fields = result_fields();
  std::vector<std::vector<unsigned char>> bufs(fields.size());
  pack_rods(row, rb, re, r, bufs);
  const std::vector<std::uint64_t> sums = rod_digests(row, rb, re, bufs);
  // 1. invalidate the rods, 2. their rows, 3. their checksums.
  write_rod_checksums(row, rb, std::vector<std::uint64_t>(sums.size(), 0));
  write_rank(row, rk);
  for (std::size_t fi = 0; fi < fields.size(); ++fi)
    if (fields[fi].span != Span::Task) slab_in(true, fi, row, rb, re, bufs[fi].data());
  write_rod_checksums(row, rb, sums);
}

std::vector<char> StoreFile::verify_rods(int row, TaskResult* out) {
  require_row(row);
  const TaskLayout& t = info.tasks[row];
  std::vector<char> done(static_cast<std::size_t>(t.n_rods), 0);
  std::vector<std::uint64_t> sums(done.size(), 0);
  h5::read_slab(rod_checksum, H5T_NATIVE_UINT64, {static_cast<hsize_t>(t.rod_offset)},
                {static_cast<hsize_t>(t.n_rods)}, sums.data(), path);
  if (!out && std::all_of(sums.begin(), sums.end(), [](std::uint64_t v) { return v == 0; }))
    return done;
  const auto& fields = result_fields();
  std::vector<std::vector<unsigned char>> bufs(fields.size());
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (fields[fi].span == Span::Task) continue;
    bufs[fi].assign(buffer_bytes(fi, t), 0);
    slab(false, fi, row, bufs[fi].data());
  }
  const std::vector<std::uint64_t> want = rod_digests(row, 0, t.n_rods, bufs);
  for (std::size_t i = 0; i < done.size(); ++i) done[i] = sums[i] != 0 && sums[i] == want[i];
  if (out) unpack_rods(row, bufs, t.n_rods, *out);
  return done;
}

void StoreFile::mark_failed(int row, const std::string& reason, int rk) {
  require_writable();
  require_row(row);
  TaskResult r;
  r.status = "failed";
  r.failure_reason = reason.substr(0, kReasonWidth);
  const auto use = no_data_fields();
  const auto& fields = result_fields();
  std::vector<std::vector<unsigned char>> bufs(fields.size());
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (!use[fi]) continue;
    bufs[fi].assign(buffer_bytes(fi, info.tasks[row]), 0);
    fields[fi].get_task(r, bufs[fi].data());
  }
  std::uint64_t bytes = 0;
  const std::uint64_t hash = digest(row, detail::kRecFailedNoData, bufs, use, bytes);
  write_record(completion, static_cast<hsize_t>(row), {0, 0, 0, 0});
  write_rank(row, rk);
  for (std::size_t fi = 0; fi < fields.size(); ++fi)
    if (use[fi]) slab(true, fi, row, bufs[fi].data());
  // No rod of a task failed without data counts as written, and its per-rod rows are padding
  // (NaN, 0), whether blocks of it were stored or not: the same bytes either way.
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (fields[fi].span == Span::Task) continue;
    std::vector<unsigned char> b(buffer_bytes(fi, info.tasks[row]));
    pad(b.data(), b.size() / elem_size(fields[fi].ty, fields[fi].strw), fields[fi].ty);
    slab(true, fi, row, b.data());
  }
  write_rod_checksums(row, 0,
                      std::vector<std::uint64_t>(static_cast<std::size_t>(info.tasks[row].n_rods)));
  write_record(completion, static_cast<hsize_t>(row),
               {detail::kRecordMagic, hash, detail::kRecFailedNoData, bytes});
}

void StoreFile::begin_task(int row) {
  require_writable();
  require_row(row);
  std::int32_t a = 0;
  h5::read_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
  ++a;
  h5::write_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
}

TaskStatus StoreFile::verify(int row, std::vector<std::vector<unsigned char>>* out) {
  require_row(row);
  TaskStatus st;
  {
    std::int32_t a = 0;
    h5::read_slab(attempts, H5T_NATIVE_INT32, {static_cast<hsize_t>(row)}, {1}, &a, path);
    st.attempts = a;
  }
  const auto rec = read_record(completion, static_cast<hsize_t>(row));
  if (rec[0] == 0 && rec[1] == 0 && rec[2] == 0 && rec[3] == 0) return st;  // pending
  if (rec[0] != detail::kRecordMagic || rec[2] < detail::kRecDone ||
      rec[2] > detail::kRecFailedNoData) {
    st.state = TaskState::Corrupt;
    st.detail = "completion record is garbled";
    return st;
  }
  const auto& fields = result_fields();
  std::vector<bool> use = rec[2] == detail::kRecFailedNoData
                              ? no_data_fields()
                              : std::vector<bool>(fields.size(), true);
  std::vector<std::vector<unsigned char>> bufs(fields.size());
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    if (!use[fi]) continue;
    if (!fields[fi].hashed && !out) continue;
    bufs[fi].assign(buffer_bytes(fi, info.tasks[row]), 0);
    slab(false, fi, row, bufs[fi].data());
  }
  std::uint64_t bytes = 0;
  const std::uint64_t hash = digest(row, rec[2], bufs, use, bytes);
  if (hash != rec[1] || bytes != rec[3]) {
    st.state = TaskState::Corrupt;
    st.detail =
        "checksum mismatch: the task's data are incomplete or were overwritten after completion";
    return st;
  }
  st.checksum = hash;
  if (rec[2] == detail::kRecDone) {
    st.state = TaskState::Done;
  } else {
    st.state = TaskState::Failed;
    for (std::size_t fi = 0; fi < fields.size(); ++fi)
      if (fields[fi].path == "tasks/failure_reason")
        st.detail = get_string(bufs[fi].data(), kReasonWidth);
  }
  if (out) *out = std::move(bufs);
  return st;
}

TaskResult StoreFile::read_task(int row) {
  std::vector<std::vector<unsigned char>> bufs;
  const TaskStatus st = verify(row, &bufs);
  const TaskLayout& t = info.tasks[row];
  if (st.state == TaskState::Pending || st.state == TaskState::Corrupt)
    throw RuntimeFailure("store '" + path + "': task row " + std::to_string(row) + " (id " + t.id +
                         ") is " + to_string(st.state) +
                         (st.detail.empty() ? "" : ": " + st.detail));
  TaskResult r;
  r.input = t.input;
  r.geometry = t.geometry;
  r.bed_id = t.bed_id;
  const auto& fields = result_fields();
  auto idx = [&](const char* p) {
    for (std::size_t fi = 0; fi < fields.size(); ++fi)
      if (fields[fi].path == p) return fi;
    throw std::logic_error(p);
  };
  for (std::size_t fi = 0; fi < fields.size(); ++fi)
    if (fields[fi].span == Span::Task && fields[fi].set_task && !bufs[fi].empty())
      fields[fi].set_task(r, bufs[fi].data());
  if (bufs[idx("rods/trapped")].empty()) return r;  // failed without data
  std::int32_t rods_done = 0;
  std::memcpy(&rods_done, bufs[idx("tasks/rods_done")].data(), 4);
  unpack_rods(row, bufs, rods_done, r);
  return r;
}

void StoreFile::unpack_rods(int row, const std::vector<std::vector<unsigned char>>& bufs,
                            int rods_done, TaskResult& r) const {
  const TaskLayout& t = info.tasks[row];
  const auto& fields = result_fields();
  r.rods.resize(static_cast<std::size_t>(rods_done));
  r.n_samples = t.n_samples;
  r.n_trace = t.n_trace;
  const std::size_t ns = static_cast<std::size_t>(t.n_samples),
                    w = static_cast<std::size_t>(info.max_samples);
  std::size_t ci = fields.size();
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    const Field& f = fields[fi];
    const std::size_t es = elem_size(f.ty, f.strw);
    if (f.span == Span::Rod) {
      for (int i = 0; i < rods_done; ++i) f.set_rod(r.rods[i], bufs[fi].data() + es * f.width * i);
    } else if (per_sample(f)) {
      std::vector<float>& dst = sample_array(r, f);
      const std::size_t nrow = static_cast<std::size_t>(rows(f, t));
      dst.resize(ns * nrow);
      for (std::size_t i = 0; i < nrow; ++i)
        std::memcpy(dst.data() + ns * i, bufs[fi].data() + 4 * w * i, 4 * ns);
    } else if (f.span == Span::Contact) {
      ci = fi;
    }
  }
  // Contact points in rod order: the used rows of each rod's slot (the rods are read first).
  r.contact_points.clear();
  if (ci == fields.size()) return;
  const std::size_t cs = static_cast<std::size_t>(contact_slot(t));
  for (int i = 0; i < rods_done; ++i) {
    const float* p = reinterpret_cast<const float*>(bufs[ci].data()) + 3 * cs * i;
    const std::size_t k = 3 * static_cast<std::size_t>(std::clamp<std::int32_t>(
                                  r.rods[i].contact_count, 0, static_cast<std::int32_t>(cs)));
    r.contact_points.insert(r.contact_points.end(), p, p + k);
  }
}
}  // namespace rodperc::store
