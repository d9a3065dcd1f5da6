#include "store/bed_group.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "bed/bed_stats.hpp"
#include "core/version.hpp"
#include "store/hash64.hpp"

namespace rodperc::store {

using h5::Hid;

namespace detail {

namespace {

// The bed's data as flat buffers; items() lists them with their dataset names, so creation,
// writing, reading and hashing share one definition.
struct BedBuffers {
  std::vector<double> positions, diameters, box{0, 0, 0};
  double phi = 0, r_max = 0, g_peak_r = 0, g_peak = 0, median_nn_gap = 0, median_nn_distance = 0;
  double gap_hist_lo = 0, gap_hist_width = 0, max_overlap = 0;
  std::int64_t overlapping_pairs = 0;
  std::vector<double> g_r_centres, g_r, nn_gap, nn_distance;
  std::vector<std::int64_t> gap_hist;

  void size(std::size_t n, std::size_t bins) {
    positions.assign(3 * n, 0);
    diameters.assign(n, 0);
    nn_gap.assign(n, 0);
    nn_distance.assign(n, 0);
    g_r_centres.assign(bins, 0);
    g_r.assign(bins, 0);
    gap_hist.assign(bins, 0);
  }
};

struct Item {
  const char* name;
  hid_t mem, ftype;
  void* data;
  std::size_t bytes;
  std::vector<hsize_t> dims;  // empty: scalar
  const char* units;
  const char* desc;
};

std::vector<Item> items(BedBuffers& b) {
  const hsize_t n = b.diameters.size(), bins = b.g_r.size();
  auto vec = [](std::vector<double>& v) { return static_cast<void*>(v.data()); };
  const hid_t D = H5T_NATIVE_DOUBLE, FD = H5T_IEEE_F64LE;
  return {
      {"positions_d_L",
       D,
       FD,
       vec(b.positions),
       8 * b.positions.size(),
       {n, 3},
       "d_L",
       "sphere centres (x, y, z); x in [0, Lx), y in [0, Ly), z in [-Lz, 0)"},
      {"diameters_d_L", D, FD, vec(b.diameters), 8 * n, {n}, "d_L", "sphere diameters"},
      {"box_d_L",
       D,
       FD,
       vec(b.box),
       24,
       {3},
       "d_L",
       "periodic box (Lx, Ly, Lz); z = 0 is the top face"},
      {"phi", D, FD, &b.phi, 8, {}, "1", "packing fraction"},
      {"g_r_max_d_L",
       D,
       FD,
       &b.r_max,
       8,
       {},
       "d_L",
       "range of g(r) (clamped to half the smallest box side)"},
      {"g_r_centres_d_L",
       D,
       FD,
       vec(b.g_r_centres),
       8 * bins,
       {bins},
       "d_L",
       "bin centres of g(r)"},
      {"g_r",
       D,
       FD,
       vec(b.g_r),
       8 * bins,
       {bins},
       "1",
       "radial distribution function of the centres"},
      {"g_peak_r_d_L", D, FD, &b.g_peak_r, 8, {}, "d_L", "bin centre of the highest g(r)"},
      {"g_peak", D, FD, &b.g_peak, 8, {}, "1", "highest g(r)"},
      {"nn_gap_d_L",
       D,
       FD,
       vec(b.nn_gap),
       8 * n,
       {n},
       "d_L",
       "per sphere: surface gap to its nearest neighbour |r_ij| - (d_i + d_j)/2 (negative: "
       "overlap)"},
      {"nn_distance_d_L",
       D,
       FD,
       vec(b.nn_distance),
       8 * n,
       {n},
       "d_L",
       "per sphere: nearest centre distance"},
      {"median_nn_gap_d_L", D, FD, &b.median_nn_gap, 8, {}, "d_L", "median of nn_gap"},
      {"median_nn_distance_d_L",
       D,
       FD,
       &b.median_nn_distance,
       8,
       {},
       "d_L",
       "median of nn_distance"},
      {"gap_hist",
       H5T_NATIVE_INT64,
       H5T_STD_I64LE,
       b.gap_hist.data(),
       8 * bins,
       {bins},
       "1",
       "histogram of nn_gap: bin k covers gap_hist_lo + [k, k+1) gap_hist_width"},
      {"gap_hist_lo_d_L", D, FD, &b.gap_hist_lo, 8, {}, "d_L", "lower edge of gap_hist"},
      {"gap_hist_width_d_L", D, FD, &b.gap_hist_width, 8, {}, "d_L", "bin width of gap_hist"},
      {"max_overlap_d_L",
       D,
       FD,
       &b.max_overlap,
       8,
       {},
       "d_L",
       "largest overlap of any pair (0 if none)"},
      {"overlapping_pairs",
       H5T_NATIVE_INT64,
       H5T_STD_I64LE,
       &b.overlapping_pairs,
       8,
       {},
       "1",
       "pairs that overlap"},
  };
}

// Every statistic stored with a bed, as (buffer member, BedStats member), in one list that
// packing and reading both walk (box and n come from the bed's own datasets).
template <class B, class S, class F>
void for_each_stat(B& b, S& s, F&& f) {
  f(b.phi, s.phi);
  f(b.r_max, s.r_max);
  f(b.g_r_centres, s.g_r_centres);
  f(b.g_r, s.g_r);
  f(b.g_peak_r, s.g_peak_r);
  f(b.g_peak, s.g_peak);
  f(b.nn_gap, s.nn_gap);
  f(b.nn_distance, s.nn_distance);
  f(b.median_nn_gap, s.median_nn_gap);
  f(b.median_nn_distance, s.median_nn_distance);
  f(b.gap_hist, s.gap_hist);
  f(b.gap_hist_lo, s.gap_hist_lo);
  f(b.gap_hist_width, s.gap_hist_width);
  f(b.max_overlap, s.max_overlap);
  f(b.overlapping_pairs, s.overlapping_pairs);
}

// A scalar or a vector, converting the element type (long <-> int64 on disk).
template <class T, class U>
void copy_value(T& to, const U& from) {
  if constexpr (requires { from.begin(); })
    to.assign(from.begin(), from.end());
  else
    to = static_cast<T>(from);
}

BedBuffers pack(const Bed& bed, const BedStats& st) {
  BedBuffers b;
  const std::size_t n = bed.size();
  b.size(n, st.g_r.size());
  for (std::size_t i = 0; i < n; ++i) {
    b.positions[3 * i] = bed.x[i];
    b.positions[3 * i + 1] = bed.y[i];
    b.positions[3 * i + 2] = bed.z[i];
    b.diameters[i] = bed.d[i];
  }
  b.box = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  for_each_stat(b, st, [](auto& buf, const auto& stat) { copy_value(buf, stat); });
  return b;
}

std::uint64_t bed_digest(const std::string& id, std::vector<Item>& its, std::uint64_t& bytes) {
  Hash64 h;
  h.add(id.data(), id.size());
  h.add_u64(kRecDone);
  bytes = 0;
  for (const Item& it : its) {
    h.add(it.data, it.bytes);
    bytes += it.bytes;
  }
  return h.digest();
}

// Reads the bed's datasets into buffers sized from the group's attributes.
BedBuffers read_buffers(hid_t g, const std::string& file) {
  BedBuffers b;
  b.size(static_cast<std::size_t>(h5::attr_int(g, "n_spheres", file)),
         static_cast<std::size_t>(h5::attr_int(g, "stats_bins", file)));
  for (Item& it : items(b)) {
    Hid d = h5::open_dataset(g, it.name, file);
    h5::read_whole(d, it.mem, it.data, file);
  }
  return b;
}

void protocol_attrs(hid_t g, const BedProtocol& p, const std::string& F) {
  h5::attr_u64(g, "protocol_seed", p.seed, F);
  h5::attr(g, "protocol_n_bed", p.n_bed, F);
  h5::attr(g, "protocol_phi_initial", p.phi_initial, F);
  h5::attr(g, "protocol_aspect_x", p.aspect_x, F);
  h5::attr(g, "protocol_aspect_y", p.aspect_y, F);
  h5::attr(g, "protocol_aspect_z", p.aspect_z, F);
  h5::attr(g, "protocol_strain_compress", p.strain_compress, F);
  h5::attr(g, "protocol_phi_max", p.phi_max, F);
  h5::attr(g, "protocol_strain_decompress", p.strain_decompress, F);
  h5::attr(g, "protocol_phi_final", p.phi_final, F);
  h5::attr(g, "protocol_dt_fraction", p.dt_fraction, F);
  h5::attr(g, "protocol_gamma_b_fraction", p.gamma_b_fraction, F);
  h5::attr(g, "protocol_affine", p.affine ? 1 : 0, F);
  h5::attr(g, "protocol_relax_ke_pe_ratio", p.relax_ke_pe_ratio, F);
  h5::attr(g, "protocol_max_relax_steps", p.max_relax_steps, F);
}

BedProtocol read_protocol(hid_t g, const std::string& F) {
  BedProtocol p;
  p.seed = h5::attr_u64(g, "protocol_seed", F);
  p.n_bed = static_cast<int>(h5::attr_int(g, "protocol_n_bed", F));
  p.phi_initial = h5::attr_double(g, "protocol_phi_initial", F);
  p.aspect_x = h5::attr_double(g, "protocol_aspect_x", F);
  p.aspect_y = h5::attr_double(g, "protocol_aspect_y", F);
  p.aspect_z = h5::attr_double(g, "protocol_aspect_z", F);
  p.strain_compress = h5::attr_double(g, "protocol_strain_compress", F);
  p.phi_max = h5::attr_double(g, "protocol_phi_max", F);
  p.strain_decompress = h5::attr_double(g, "protocol_strain_decompress", F);
  p.phi_final = h5::attr_double(g, "protocol_phi_final", F);
  p.dt_fraction = h5::attr_double(g, "protocol_dt_fraction", F);
  p.gamma_b_fraction = h5::attr_double(g, "protocol_gamma_b_fraction", F);
  p.affine = h5::attr_int(g, "protocol_affine", F) != 0;
  p.relax_ke_pe_ratio = h5::attr_double(g, "protocol_relax_ke_pe_ratio", F);
  p.max_relax_steps = static_cast<int>(h5::attr_int(g, "protocol_max_relax_steps", F));
  return p;
}

Hid bed_group(hid_t beds, const std::string& id, const std::string& file) {
  if (!h5::exists(beds, id)) throw RuntimeFailure("'" + file + "' has no bed '" + id + "'");
  return h5::open_group(beds, id, file);
}

}  // namespace

void write_material_attrs(hid_t obj, const Material& m, const std::string& F) {
  h5::attr(obj, "d_L_cm", m.d_L_cm, F);
  h5::attr(obj, "rho_g_cm3", m.rho_g_cm3, F);
  h5::attr(obj, "k_n_dyn_cm", m.k_n_dyn_cm, F);
  h5::attr(obj, "gamma_n_g_s", m.gamma_n_g_s, F);
  h5::attr(obj, "g_cm_s2", m.g_cm_s2, F);
  h5::attr(obj, "T_s", m.T_s(), F);
  h5::attr(obj, "V_cm_s", m.V_cm_s(), F);
  h5::attr(obj, "m_L_g", m.m_L_g(), F);
}

Material read_material_attrs(hid_t obj, const std::string& F) {
  Material m;
  m.d_L_cm = h5::attr_double(obj, "d_L_cm", F);
  m.rho_g_cm3 = h5::attr_double(obj, "rho_g_cm3", F);
  m.k_n_dyn_cm = h5::attr_double(obj, "k_n_dyn_cm", F);
  m.gamma_n_g_s = h5::attr_double(obj, "gamma_n_g_s", F);
  m.g_cm_s2 = h5::attr_double(obj, "g_cm_s2", F);
  return m;
}

void create_bed_group(hid_t beds, const BedSlot& slot, const std::string& F) {
  if (slot.stats_bins < 1) throw InputError("bed '" + slot.id + "': stats_bins must be >= 1");
  Hid g = h5::create_group(beds, slot.id, F);
  h5::attr(g, "id", slot.id, F);
  h5::attr(g, "origin", slot.origin, F);
  h5::attr(g, "n_spheres", slot.n_spheres, F);
  h5::attr(g, "stats_bins", slot.stats_bins, F);
  h5::attr(g, "stats_r_max_d_L", slot.stats_r_max_d_L, F);
  protocol_attrs(g, slot.protocol, F);
  BedBuffers b;
  b.size(static_cast<std::size_t>(slot.n_spheres), static_cast<std::size_t>(slot.stats_bins));
  for (const Item& it : items(b))
    h5::create_dataset(g, it.name, it.ftype, it.dims, it.units, it.desc, F);
  h5::create_dataset(g, "completion", H5T_STD_U64LE, {4}, "1",
                     "completion record [magic, checksum, state (1 written), bytes hashed]; all 0: "
                     "not written yet",
                     F);
}

std::uint64_t bed_group_bytes(const BedSlot& slot) {
  // The layout is linear in spheres and bins: measure it on tiny buffers rather than
  // allocating a bed's worth (an absurd n_spheres must be estimated, not allocated).
  auto bytes_of = [](std::size_t n, std::size_t bins) {
    BedBuffers b;
    b.size(n, bins);
    std::uint64_t s = 32;  // the completion record
    for (const Item& it : items(b)) s += it.bytes;
    return s;
  };
  // Once per process: the layout does not change, and a sweep of 10^6 seeds asks for 10^6 beds.
  static const std::uint64_t base = bytes_of(0, 0);
  static const std::uint64_t per_sphere = bytes_of(1, 0) - base, per_bin = bytes_of(0, 1) - base;
  return base + per_sphere * static_cast<std::uint64_t>(std::max<std::int64_t>(slot.n_spheres, 0)) +
         per_bin * static_cast<std::uint64_t>(std::max(slot.stats_bins, 0));
}

BedSlot read_bed_slot(hid_t beds, const std::string& id, const std::string& F) {
  Hid g = bed_group(beds, id, F);
  BedSlot s;
  s.id = h5::attr_string(g, "id", F);
  s.origin = h5::attr_string(g, "origin", F);
  s.n_spheres = h5::attr_int(g, "n_spheres", F);
  s.stats_bins = static_cast<int>(h5::attr_int(g, "stats_bins", F));
  s.stats_r_max_d_L = h5::attr_double(g, "stats_r_max_d_L", F);
  s.protocol = read_protocol(g, F);
  return s;
}

void write_bed_group(hid_t beds, const BedSlot& slot, const Bed& bed, const BedStats& st,
                     const std::string& F) {
  const std::string who = "bed '" + slot.id + "' of '" + F + "'";
  if (bed.id != slot.id) throw RuntimeFailure(who + ": the bed given has id '" + bed.id + "'");
  if (static_cast<std::int64_t>(bed.size()) != slot.n_spheres || bed.y.size() != bed.size() ||
      bed.z.size() != bed.size() || bed.d.size() != bed.size())
    throw RuntimeFailure(who + ": the layout holds " + std::to_string(slot.n_spheres) +
                         " spheres, the bed has " + std::to_string(bed.size()) +
                         " (or x, y, z, d differ in length)");
  if (st.g_r.size() != static_cast<std::size_t>(slot.stats_bins) ||
      st.g_r_centres.size() != st.g_r.size() || st.gap_hist.size() != st.g_r.size() ||
      st.nn_gap.size() != bed.size() || st.nn_distance.size() != bed.size())
    throw RuntimeFailure(who + ": its statistics do not have " + std::to_string(slot.stats_bins) +
                         " bins and one gap per sphere");
  Hid g = bed_group(beds, slot.id, F);
  Hid rec = h5::open_dataset(g, "completion", F);
  const std::uint64_t zero[4] = {0, 0, 0, 0};
  h5::write_slab(rec, H5T_NATIVE_UINT64, {0}, {4}, zero, F);
  BedBuffers b = pack(bed, st);
  auto its = items(b);
  for (const Item& it : its) {
    Hid d = h5::open_dataset(g, it.name, F);
    h5::write_whole(d, it.mem, it.data, F);
  }
  std::uint64_t bytes = 0;
  const std::uint64_t hash = bed_digest(slot.id, its, bytes);
  const std::uint64_t r[4] = {kRecordMagic, hash, kRecDone, bytes};
  h5::write_slab(rec, H5T_NATIVE_UINT64, {0}, {4}, r, F);
}

TaskStatus verify_bed_group(hid_t beds, const std::string& id, const std::string& F) {
  Hid g = bed_group(beds, id, F);
  Hid recd = h5::open_dataset(g, "completion", F);
  std::uint64_t rec[4] = {};
  h5::read_slab(recd, H5T_NATIVE_UINT64, {0}, {4}, rec, F);
  TaskStatus st;
  if (rec[0] == 0 && rec[1] == 0 && rec[2] == 0 && rec[3] == 0) return st;
  if (rec[0] != kRecordMagic || rec[2] != kRecDone) {
    st.state = TaskState::Corrupt;
    st.detail = "completion record is garbled";
    return st;
  }
  BedBuffers b = read_buffers(g, F);
  auto its = items(b);
  std::uint64_t bytes = 0;
  const std::uint64_t hash = bed_digest(id, its, bytes);
  if (hash != rec[1] || bytes != rec[3]) {
    st.state = TaskState::Corrupt;
    st.detail = "checksum mismatch: the bed's data are incomplete or were overwritten";
    return st;
  }
  st.state = TaskState::Done;
  st.checksum = hash;
  return st;
}

namespace {
void require_written(hid_t beds, const std::string& id, const std::string& F) {
  const TaskStatus st = verify_bed_group(beds, id, F);
  if (st.state != TaskState::Done)
    throw RuntimeFailure("bed '" + id + "' of '" + F + "' is " + to_string(st.state) +
                         (st.detail.empty() ? " (not written yet)" : ": " + st.detail));
}
}  // namespace

Bed read_bed_group(hid_t beds, const std::string& id, const std::string& F) {
  require_written(beds, id, F);
  Hid g = bed_group(beds, id, F);
  const BedBuffers b = read_buffers(g, F);
  Bed bed;
  bed.id = h5::attr_string(g, "id", F);
  bed.origin = h5::attr_string(g, "origin", F);
  bed.protocol = read_protocol(g, F);
  bed.box.Lx_d_L = b.box[0];
  bed.box.Ly_d_L = b.box[1];
  bed.box.Lz_d_L = b.box[2];
  const std::size_t n = b.diameters.size();
  bed.x.resize(n);
  bed.y.resize(n);
  bed.z.resize(n);
  bed.d = b.diameters;
  for (std::size_t i = 0; i < n; ++i) {
    bed.x[i] = b.positions[3 * i];
    bed.y[i] = b.positions[3 * i + 1];
    bed.z[i] = b.positions[3 * i + 2];
  }
  return bed;
}

BedStats read_bed_stats_group(hid_t beds, const std::string& id, const std::string& F) {
  require_written(beds, id, F);
  Hid g = bed_group(beds, id, F);
  const BedBuffers b = read_buffers(g, F);
  BedStats s;
  s.n = b.diameters.size();
  s.box.Lx_d_L = b.box[0];
  s.box.Ly_d_L = b.box[1];
  s.box.Lz_d_L = b.box[2];
  for_each_stat(b, s, [](const auto& buf, auto& stat) { copy_value(stat, buf); });
  return s;
}

}  // namespace detail

}  // namespace rodperc::store
