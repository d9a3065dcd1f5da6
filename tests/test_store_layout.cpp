// The HDF5 store: bit-exact round trips of real task results and beds, completion records that
// detect partial or overwritten data, the task table, refusals of foreign files.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "scratch_dir.hpp"
#include "store/bed_file.hpp"
#include "store/hash64.hpp"
#include "store/store.hpp"
#include "task_input.hpp"

using namespace rodperc;
using namespace rodperc::store;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return rodperc::testing::scratch_in("store", name); }

const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 300, Material{});
  return bed;
}

TaskInput input(double R, double A, int n, std::uint64_t seed, int rods, double t_end) {
  return rodperc::testing::task_input(R, A, n, seed, rods, t_end);
}

// Results reused by several tests (each run_task costs well under a second).
struct Runs {
  TaskResult rod, fat, sphere, failed;
};
const Runs& runs() {
  static const Runs r = [] {
    Runs x;
    TaskInput rod = input(7, 3.01, 5, 1, 8, 15);
    rod.run.trace_rods = 5;  // rods 0..4 of 8 traced (/trace)
    x.rod = run_task(small_bed(), rod);
    TaskInput fat = input(5, 5, 5, 2, 6, 30);  // L* = 1 at R = 5: traps (Z = 5)
    fat.run.trace_rods = 100;                  // more than the rods: all 6 traced
    x.fat = run_task(small_bed(), fat);
    TaskInput s = input(7, 1, 1, 3, 4, 5);
    s.run.sample_dt_T = 0.1;  // fewer samples than the others: padded trajectory rows
    x.sphere = run_task(small_bed(), s);
    TaskInput f = input(7, 3.01, 5, 4, 3, 8);
    f.run.dt_fraction = 3.0;  // unstable: the task fails with partial results
    f.run.trace_rods = 2;
    x.failed = run_task(small_bed(), f);
    return x;
  }();
  return r;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }
std::uint32_t bits(float x) { return std::bit_cast<std::uint32_t>(x); }

#define EXPECT_SAME(a, b) EXPECT_EQ(bits(a), bits(b)) << #a << ": " << (a) << " vs " << (b)

void expect_same_geometry(const RodGeometry& a, const RodGeometry& b) {
  EXPECT_SAME(a.size_ratio, b.size_ratio);
  EXPECT_SAME(a.A, b.A);
  EXPECT_SAME(a.Lstar, b.Lstar);
  EXPECT_EQ(a.n, b.n);
  EXPECT_SAME(a.d_S_d_L, b.d_S_d_L);
  EXPECT_SAME(a.l_d_L, b.l_d_L);
  EXPECT_SAME(a.delta_d_L, b.delta_d_L);
  EXPECT_SAME(a.half_axis_d_L, b.half_axis_d_L);
  ASSERT_EQ(a.offsets_d_L.size(), b.offsets_d_L.size());
  for (std::size_t i = 0; i < a.offsets_d_L.size(); ++i)
    EXPECT_SAME(a.offsets_d_L[i], b.offsets_d_L[i]);
  EXPECT_SAME(a.M_g, b.M_g);
  EXPECT_SAME(a.I_perp_g_cm2, b.I_perp_g_cm2);
  EXPECT_SAME(a.M_m_L, b.M_m_L);
  EXPECT_SAME(a.I_perp_m_L_d_L2, b.I_perp_m_L_d_L2);
  EXPECT_SAME(a.contact.m_eff_g, b.contact.m_eff_g);
  EXPECT_SAME(a.contact.t_c_s, b.contact.t_c_s);
  EXPECT_SAME(a.contact.e, b.contact.e);
  EXPECT_SAME(a.dt_s, b.dt_s);
  EXPECT_SAME(a.dt_T, b.dt_T);
}

void expect_same_input(const TaskInput& a, const TaskInput& b) {
  EXPECT_SAME(a.size_ratio, b.size_ratio);
  EXPECT_SAME(a.A, b.A);
  EXPECT_EQ(a.n, b.n);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_SAME(a.material.d_L_cm, b.material.d_L_cm);
  EXPECT_SAME(a.material.rho_g_cm3, b.material.rho_g_cm3);
  EXPECT_SAME(a.material.k_n_dyn_cm, b.material.k_n_dyn_cm);
  EXPECT_SAME(a.material.gamma_n_g_s, b.material.gamma_n_g_s);
  EXPECT_SAME(a.material.g_cm_s2, b.material.g_cm_s2);
  const RunParams &p = a.run, &q = b.run;
  EXPECT_EQ(p.n_rods, q.n_rods);
  EXPECT_SAME(p.t_end_T, q.t_end_T);
  EXPECT_SAME(p.sample_dt_T, q.sample_dt_T);
  EXPECT_SAME(p.dt_fraction, q.dt_fraction);
  EXPECT_SAME(p.trap_window_T, q.trap_window_T);
  EXPECT_SAME(p.trap_threshold_V, q.trap_threshold_V);
  EXPECT_SAME(p.confirm_window_T, q.confirm_window_T);
  EXPECT_SAME(p.percolating_vz_V, q.percolating_vz_V);
  EXPECT_SAME(p.percolating_depth_d_L, q.percolating_depth_d_L);
  EXPECT_EQ(p.clip_attractive, q.clip_attractive);
  EXPECT_SAME(p.skin_d_L, q.skin_d_L);
  EXPECT_EQ(p.contact_sample_per_rod, q.contact_sample_per_rod);
  EXPECT_SAME(p.max_overlap_fraction, q.max_overlap_fraction);
  EXPECT_EQ(p.trace_rods, q.trace_rods);
}

void expect_same_result(const TaskResult& a, const TaskResult& b) {
  expect_same_input(a.input, b.input);
  expect_same_geometry(a.geometry, b.geometry);
  EXPECT_EQ(a.bed_id, b.bed_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.failure_reason, b.failure_reason);
  ASSERT_EQ(a.rods.size(), b.rods.size());
  for (std::size_t i = 0; i < a.rods.size(); ++i) {
    const RodResult &r = a.rods[i], &s = b.rods[i];
    SCOPED_TRACE("rod " + std::to_string(i));
    EXPECT_EQ(r.trapped, s.trapped);
    EXPECT_SAME(r.trap_time_T, s.trap_time_T);
    EXPECT_SAME(r.trap_depth_d_L, s.trap_depth_d_L);
    EXPECT_EQ(r.Z_trap, s.Z_trap);
    EXPECT_EQ(r.distinct_trap, s.distinct_trap);
    EXPECT_SAME(r.theta_trap_deg, s.theta_trap_deg);
    EXPECT_SAME(r.psi_trap_deg, s.psi_trap_deg);
    for (int k = 0; k < kTrapContactSlots; ++k)
      EXPECT_SAME(r.contact_polar_trap_deg[k], s.contact_polar_trap_deg[k]);
    EXPECT_SAME(r.entry_time_T, s.entry_time_T);
    EXPECT_SAME(r.inst_trap_time_T, s.inst_trap_time_T);
    EXPECT_SAME(r.inst_trap_depth_d_L, s.inst_trap_depth_d_L);
    EXPECT_EQ(r.false_stops, s.false_stops);
    EXPECT_SAME(r.final_z_d_L, s.final_z_d_L);
    EXPECT_EQ(r.frozen, s.frozen);
    EXPECT_EQ(r.steps, s.steps);
    EXPECT_EQ(r.contact_count, s.contact_count);
    EXPECT_EQ(std::memcmp(&r.perc, &s.perc, sizeof(PercolatingStats)), 0);
  }
  const PercolatingStats &p = a.perc, &q = b.perc;
  EXPECT_EQ(p.samples, q.samples);
  EXPECT_EQ(p.samples_in_contact, q.samples_in_contact);
  for (int i = 0; i < kThetaBins; ++i) {
    EXPECT_EQ(p.theta_hist[i], q.theta_hist[i]);
    EXPECT_SAME(p.vz_sum_by_theta_V[i], q.vz_sum_by_theta_V[i]);
  }
  for (int i = 0; i < kContactAngleBins; ++i)
    EXPECT_EQ(p.contact_angle_hist[i], q.contact_angle_hist[i]);
  EXPECT_SAME(p.Z_sum, q.Z_sum);
  for (int i = 0; i < 3; ++i) {
    EXPECT_SAME(p.v_sum[i], q.v_sum[i]);
    EXPECT_SAME(p.v2v_sum[i], q.v2v_sum[i]);
  }
  for (int i = 0; i < 6; ++i) EXPECT_SAME(p.vv_sum[i], q.vv_sum[i]);
  EXPECT_SAME(p.v4_sum, q.v4_sum);
  EXPECT_SAME(p.omega2_sum, q.omega2_sum);
  EXPECT_SAME(p.Erot2_sum, q.Erot2_sum);
  ASSERT_EQ(a.contact_points.size(), b.contact_points.size());
  for (std::size_t i = 0; i < a.contact_points.size(); ++i)
    EXPECT_SAME(a.contact_points[i], b.contact_points[i]);
  EXPECT_EQ(a.n_samples, b.n_samples);
  ASSERT_EQ(a.traj_z_d_L.size(), b.traj_z_d_L.size());
  ASSERT_EQ(a.traj_theta_deg.size(), b.traj_theta_deg.size());
  ASSERT_EQ(a.traj_vz_V.size(), b.traj_vz_V.size());
  EXPECT_EQ(0, std::memcmp(a.traj_z_d_L.data(), b.traj_z_d_L.data(), 4 * a.traj_z_d_L.size()));
  EXPECT_EQ(0, std::memcmp(a.traj_theta_deg.data(), b.traj_theta_deg.data(),
                           4 * a.traj_theta_deg.size()));
  EXPECT_EQ(0, std::memcmp(a.traj_vz_V.data(), b.traj_vz_V.data(), 4 * a.traj_vz_V.size()));
  EXPECT_EQ(a.n_trace, b.n_trace);
  for (auto m : {&TaskResult::trace_x_d_L, &TaskResult::trace_y_d_L, &TaskResult::trace_ux,
                 &TaskResult::trace_uy, &TaskResult::trace_uz}) {
    ASSERT_EQ((a.*m).size(), (b.*m).size());
    EXPECT_EQ(0, std::memcmp((a.*m).data(), (b.*m).data(), 4 * (a.*m).size()));
  }
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.rod_steps, b.rod_steps);
  EXPECT_SAME(a.t_reached_T, b.t_reached_T);
  EXPECT_SAME(a.wall_s, b.wall_s);
  EXPECT_EQ(a.kinetic_stats_samples, b.kinetic_stats_samples);
}

TaskSlot slot_of(const std::string& id, const TaskInput& in) {
  TaskSlot s;
  s.id = id;
  s.input = in;
  s.bed_index = 0;
  return s;
}

// The campaign spec of these tests: rows 0..5.
StoreLayoutSpec campaign_spec() {
  const Runs& r = runs();
  StoreLayoutSpec spec;
  spec.kind = "campaign";
  spec.beds.push_back(bed_slot(small_bed()));
  spec.tasks.push_back(slot_of("rod", r.rod.input));
  spec.tasks.push_back(slot_of("fat", r.fat.input));
  spec.tasks.push_back(slot_of("sphere", r.sphere.input));
  spec.tasks.push_back(slot_of("pending", input(7, 2, 5, 9, 2, 3)));
  spec.tasks.push_back(slot_of("refused", input(7, 2.5, 5, 10, 2, 3)));
  spec.tasks.push_back(slot_of("failed", r.failed.input));
  spec.meta["sweep"] = R"({"name": "test"})";
  return spec;
}

std::string write_campaign(const std::string& name) {
  const std::string path = scratch(name).string();
  const Runs& r = runs();
  StoreWriter w = StoreWriter::create(path, campaign_spec());
  w.write_bed(0, small_bed(), compute_bed_stats(small_bed()));
  w.begin_task(0);
  w.write_task(0, r.rod, 3);
  w.begin_task(1);
  w.begin_task(1);
  w.write_task(1, r.fat, 1);
  w.write_task(2, r.sphere, 2);
  w.mark_failed(4, "refused by the test", 1);
  w.write_task(5, r.failed, 1);
  w.close();
  return path;
}

// Raw access to the file, as a crash or a disk error would leave it.
struct RawFile {
  hid_t f;
  explicit RawFile(const std::string& path) : f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~RawFile() { H5Fclose(f); }
  haddr_t offset(const char* dset) {
    hid_t d = H5Dopen2(f, dset, H5P_DEFAULT);
    haddr_t o = H5Dget_offset(d);
    H5Dclose(d);
    return o;
  }
};

}  // namespace

TEST(StoreHash, Xxh64KnownVectors) {
  EXPECT_EQ(Hash64::of("", 0), 0xEF46DB3751D8E999ULL);
  EXPECT_EQ(Hash64::of("a", 1), 0xD24EC4F1A98C6E5BULL);
  EXPECT_EQ(Hash64::of("abc", 3), 0x44BC2CF5AD770999ULL);
  const std::string s = "Nobody inspects the spammish repetition";
  EXPECT_EQ(Hash64::of(s.data(), s.size()), 0xFBCEA83C8A378BF1ULL);
  // Streaming in odd pieces gives the same digest.
  std::string big(1000, 'x');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 31 + 7);
  Hash64 h;
  for (std::size_t i = 0, k = 1; i < big.size(); i += k, k = k % 37 + 1)
    h.add(big.data() + i, std::min(k, big.size() - i));
  EXPECT_EQ(h.digest(), Hash64::of(big.data(), big.size()));
}

TEST(StoreLayout, ResultsAreWhatTheTestNeeds) {
  const Runs& r = runs();
  EXPECT_EQ(r.rod.status, "done");
  EXPECT_GT(r.fat.trapped_count(), 0)
      << "the trapping task should trap rods (contact fields exercised)";
  EXPECT_FALSE(r.fat.contact_points.empty());
  EXPECT_NE(r.sphere.n_samples, r.rod.n_samples);
  EXPECT_EQ(r.failed.status, "failed");
  EXPECT_LT(r.failed.rods.size(), 3u);
  // The layout predicts what run_task produces.
  for (const TaskResult* t : {&r.rod, &r.fat, &r.sphere})
    EXPECT_EQ(task_sampling(t->input.run, t->geometry).n_samples, t->n_samples);
}

TEST(StoreLayout, RoundTripIsBitExactOnEveryField) {
  const std::string path = write_campaign("roundtrip.h5");
  StoreReader rd(path);
  const StoreInfo& info = rd.info();
  EXPECT_EQ(info.format_version, kStoreFormatVersion);
  EXPECT_EQ(info.code_version, kCodeVersion);
  EXPECT_EQ(info.kind, "campaign");
  ASSERT_EQ(info.tasks.size(), 6u);
  EXPECT_EQ(info.task_row("fat"), 1);
  EXPECT_EQ(rd.meta("sweep"), R"({"name": "test"})");
  EXPECT_EQ(rd.meta("absent"), "");
  const Runs& r = runs();
  {
    SCOPED_TRACE("rod");
    expect_same_result(rd.read_task(0), r.rod);
  }
  {
    SCOPED_TRACE("fat");
    expect_same_result(rd.read_task(1), r.fat);
  }
  {
    SCOPED_TRACE("sphere");
    expect_same_result(rd.read_task(2), r.sphere);
  }
  {
    SCOPED_TRACE("failed with data");
    expect_same_result(rd.read_task(5), r.failed);
  }
  // Table rows hold the geometry of the inputs.
  expect_same_geometry(info.tasks[1].geometry, r.fat.geometry);
  EXPECT_EQ(info.tasks[2].n_samples, r.sphere.n_samples);
  EXPECT_EQ(info.max_samples, std::max(r.rod.n_samples, r.fat.n_samples));
  EXPECT_EQ(info.tasks[1].rod_offset, 8);
  EXPECT_EQ(info.n_rods_total, 8 + 6 + 4 + 2 + 2 + 3);
  // Traced rods: 5 of rod, all 6 of fat, 2 of failed; rows in task order.
  EXPECT_EQ(info.tasks[0].n_trace, 5);
  EXPECT_EQ(info.tasks[1].n_trace, 6);
  EXPECT_EQ(info.tasks[1].trace_offset, 5);
  EXPECT_EQ(info.tasks[2].n_trace, 0);
  EXPECT_EQ(info.tasks[5].trace_offset, 11);
  EXPECT_EQ(info.n_trace_total, 13);
  EXPECT_EQ(r.rod.n_trace, 5);
  EXPECT_EQ(r.fat.n_trace, 6);
  // States, attempts, ranks.
  const auto st = rd.verify_all();
  EXPECT_EQ(st[0].state, TaskState::Done);
  EXPECT_EQ(st[1].state, TaskState::Done);
  EXPECT_EQ(st[2].state, TaskState::Done);
  EXPECT_EQ(st[3].state, TaskState::Pending);
  EXPECT_EQ(st[4].state, TaskState::Failed);
  EXPECT_EQ(st[4].detail, "refused by the test");
  EXPECT_EQ(st[5].state, TaskState::Failed);
  EXPECT_EQ(st[5].detail, r.failed.failure_reason);
  EXPECT_EQ(st[1].attempts, 2);
  EXPECT_EQ(st[0].attempts, 1);
  EXPECT_EQ(st[3].attempts, 0);
  EXPECT_EQ(rd.ranks()[0], 3);
  EXPECT_EQ(rd.ranks()[3], -1);
  EXPECT_THROW(rd.read_task(3), RuntimeFailure);  // pending
  const TaskResult refused = rd.read_task(4);
  EXPECT_EQ(refused.status, "failed");
  EXPECT_EQ(refused.failure_reason, "refused by the test");
  EXPECT_TRUE(refused.rods.empty());
  // The bed inside the store.
  EXPECT_EQ(rd.verify_bed(0).state, TaskState::Done);
  const Bed b = rd.read_bed(0);
  EXPECT_EQ(b.id, small_bed().id);
  EXPECT_EQ(0, std::memcmp(b.z.data(), small_bed().z.data(), 8 * b.z.size()));
}

TEST(StoreLayout, ChecksumIsAFingerprintOfTheResultsNotOfTheRow) {
  // The same task written at another row of another store, by another rank, after a different
  // wall time, has the same checksum: stores can be compared task by task through it.
  const std::string a = write_campaign("fingerprint_a.h5");
  StoreLayoutSpec spec;
  spec.beds.push_back(bed_slot(small_bed()));
  spec.tasks.push_back(slot_of("sphere", runs().sphere.input));
  spec.tasks.push_back(slot_of("rod", runs().rod.input));
  const std::string b = scratch("fingerprint_b.h5").string();
  {
    StoreWriter w = StoreWriter::create(b, spec);
    TaskResult again = runs().rod;
    again.wall_s = 123.0;
    w.write_task(1, again, 7);
    w.close();
  }
  StoreReader ra(a), rb(b);
  const TaskStatus sa = ra.verify_task(0), sb = rb.verify_task(1);
  ASSERT_EQ(sb.state, TaskState::Done);
  EXPECT_EQ(sa.checksum, sb.checksum);
  EXPECT_NE(sa.checksum, ra.verify_task(1).checksum);
}

// Tasks in blocks (docs/store_layout.md): blocks of rods written apart, then combined, give the
// task's checksum (every hashed byte) of the unsplit write; the rods' own checksums show which
// blocks are stored.
TEST(StoreBlocks, BlocksThenCombineStoreTheUnsplitTask) {
  const std::string a = write_campaign("blocks_whole.h5");
  const std::string b = scratch("blocks_split.h5").string();
  const TaskInput& in = runs().rod.input;  // 8 rods, rods 0..4 traced
  {
    StoreWriter w = StoreWriter::create(b, campaign_spec());
    EXPECT_EQ(w.verify_rods(0), std::vector<char>(8, 0));
    w.write_rods(0, 3, run_task(small_bed(), in, 3, 6), 2);  // traced rods 3, 4
    EXPECT_EQ(w.verify_rods(0), (std::vector<char>{0, 0, 0, 1, 1, 1, 0, 0}));
    EXPECT_THROW(w.read_rods(0), RuntimeFailure);  // not every rod is stored
    w.write_rods(0, 0, run_task(small_bed(), in, 0, 3), 1);
    w.write_rods(0, 6, run_task(small_bed(), in, 6, 8), 1);
    EXPECT_EQ(w.verify_rods(0), std::vector<char>(8, 1));
    EXPECT_EQ(w.verify_task(0).state, TaskState::Pending);  // not combined yet
    TaskResult r = w.read_rods(0);
    combine_rods(r, r.geometry.dt_T);
    w.write_task_rows(0, r, 3);
    // A failure without data leaves no rod counted as stored.
    w.write_rods(3, 0, run_task(small_bed(), input(7, 2, 5, 9, 2, 3), 0, 1), 1);
    EXPECT_EQ(w.verify_rods(3), (std::vector<char>{1, 0}));
    w.mark_failed(3, "refused by the test", 1);
    EXPECT_EQ(w.verify_rods(3), std::vector<char>(2, 0));
    w.close();
  }
  StoreReader ra(a), rb(b);
  const TaskStatus sa = ra.verify_task(0), sb = rb.verify_task(0);
  ASSERT_EQ(sb.state, TaskState::Done);
  EXPECT_EQ(sa.checksum, sb.checksum);
  TaskResult whole = ra.read_task(0), split = rb.read_task(0);
  whole.wall_s = split.wall_s = 0;
  expect_same_result(whole, split);
  EXPECT_EQ(rb.verify_rods(0), std::vector<char>(8, 1));
  EXPECT_EQ(ra.verify_rods(0), std::vector<char>(8, 1));  // an unsplit write stores them too
}

TEST(StoreVerify, DetectsDataOverwrittenAfterTheRecord) {
  const std::string path = write_campaign("corrupt_value.h5");
  const TaskLayout t = StoreReader(path).info().tasks[1];
  {
    RawFile raw(path);
    hid_t d = H5Dopen2(raw.f, "rods/trap_depth_d_L", H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    const hsize_t start = static_cast<hsize_t>(t.rod_offset) + 2, count = 1;
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
    hid_t ms = H5Screate_simple(1, &count, nullptr);
    double v = 0;
    H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &v);
    v = std::nextafter(v, 1e300);  // one ulp
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &v), 0);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
  }
  StoreReader rd(path);
  const TaskStatus st = rd.verify_task(1);
  EXPECT_EQ(st.state, TaskState::Corrupt);
  EXPECT_NE(st.detail.find("checksum"), std::string::npos);
  EXPECT_THROW(rd.read_task(1), RuntimeFailure);
  EXPECT_EQ(rd.verify_task(0).state, TaskState::Done);  // neighbours untouched
  EXPECT_EQ(rd.verify_task(2).state, TaskState::Done);
}

TEST(StoreVerify, TheChecksumCoversTheFullTrajectories) {
  const std::string path = write_campaign("corrupt_trace.h5");
  const TaskLayout t = StoreReader(path).info().tasks[1];
  ASSERT_GT(t.n_trace, 3);
  {
    RawFile raw(path);
    hid_t d = H5Dopen2(raw.f, "trace/ux", H5P_DEFAULT);
    hid_t fs = H5Dget_space(d);
    const hsize_t start[2] = {static_cast<hsize_t>(t.trace_offset) + 3, 7}, count[2] = {1, 1};
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
    hid_t ms = H5Screate_simple(2, count, nullptr);
    float v = 0;
    H5Dread(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, &v);
    v = std::nextafter(v, 2.f);  // one ulp
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, &v), 0);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
  }
  StoreReader rd(path);
  EXPECT_EQ(rd.verify_task(1).state, TaskState::Corrupt);
  EXPECT_EQ(rd.verify_task(0).state, TaskState::Done);  // its traced rows are before
}

TEST(StoreVerify, DetectsATruncatedSliceAndRecoversOnRewrite) {
  // A kill after the record but before the data reached the file: the task's trajectory rows
  // hold zeros (bytes overwritten directly in the file, below HDF5).
  const std::string path = write_campaign("corrupt_truncated.h5");
  const StoreInfo info = StoreReader(path).info();
  const TaskLayout t = info.tasks[0];
  haddr_t off = 0;
  {
    RawFile raw(path);
    off = raw.offset("traj/vz_V");
  }
  ASSERT_NE(off, HADDR_UNDEF);
  const std::size_t row_bytes = 4 * static_cast<std::size_t>(info.max_samples);
  const std::size_t first = static_cast<std::size_t>(t.rod_offset) * row_bytes;
  const std::size_t half =
      row_bytes * static_cast<std::size_t>(t.n_rods) / 2;  // second half of the slice
  {
    std::vector<char> zeros(half, 0);
    const int fd = ::open(path.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::pwrite(fd, zeros.data(), zeros.size(), static_cast<off_t>(off + first + half)),
              static_cast<ssize_t>(zeros.size()));
    ::close(fd);
  }
  {
    StoreReader rd(path);
    EXPECT_EQ(rd.verify_task(0).state, TaskState::Corrupt);
    EXPECT_EQ(rd.verify_task(1).state, TaskState::Done);
  }
  // Resume: the store reopens for writing, the task is recomputed and verifies again.
  {
    StoreWriter w = StoreWriter::open(path);
    EXPECT_EQ(w.verify_task(0).state, TaskState::Corrupt);
    w.begin_task(0);
    w.write_task(0, runs().rod, 0);
    EXPECT_EQ(w.verify_task(0).state, TaskState::Done);
    w.close();
  }
  StoreReader rd(path);
  EXPECT_EQ(rd.verify_task(0).state, TaskState::Done);
  EXPECT_EQ(rd.verify_task(0).attempts, 2);
  expect_same_result(rd.read_task(0), runs().rod);
}

TEST(StoreVerify, AGarbledRecordIsCorruptAndAZeroRecordPending) {
  const std::string path = write_campaign("corrupt_record.h5");
  {
    RawFile raw(path);
    hid_t d = H5Dopen2(raw.f, "tasks/completion", H5P_DEFAULT);
    std::vector<std::uint64_t> rec(6 * 4);
    H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data());
    rec[0 * 4 + 0] ^= 1;  // row 0: magic broken
    rec[1 * 4 + 0] = rec[1 * 4 + 1] = rec[1 * 4 + 2] = rec[1 * 4 + 3] =
        0;               // row 1: never completed
    rec[2 * 4 + 2] = 2;  // row 2: state changed from done to failed: the hash covers the state
    H5Dwrite(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data());
    H5Dclose(d);
  }
  StoreReader rd(path);
  EXPECT_EQ(rd.verify_task(0).state, TaskState::Corrupt);
  EXPECT_EQ(rd.verify_task(1).state, TaskState::Pending);
  EXPECT_EQ(rd.verify_task(2).state, TaskState::Corrupt);
  EXPECT_EQ(rd.verify_task(4).state, TaskState::Failed);
}

TEST(StoreWriter, RefusesResultsThatDoNotFitTheRow) {
  const std::string path = scratch("wrong_row.h5").string();
  StoreWriter w = StoreWriter::create(path, campaign_spec());
  EXPECT_THROW(w.write_task(0, runs().fat, 0), RuntimeFailure);        // another task's result
  TaskResult partial = run_task(small_bed(), runs().rod.input, 0, 3);  // a block of rods
  EXPECT_THROW(w.write_task(0, partial, 0), RuntimeFailure);
  EXPECT_THROW(w.write_task(99, runs().rod, 0), InputError);
  EXPECT_EQ(w.verify_task(0).state, TaskState::Pending);
  w.close();
}

TEST(StoreWriter, RefusesInvalidLayouts) {
  StoreLayoutSpec spec = campaign_spec();
  spec.tasks[1].id = spec.tasks[0].id;
  EXPECT_THROW(plan_layout(spec), InputError);
  spec = campaign_spec();
  spec.tasks[0].input.A = 9;  // A > n = 5
  try {
    plan_layout(spec);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("task 0 (id rod)"), std::string::npos) << e.what();
  }
  spec = campaign_spec();
  spec.tasks[0].bed_index = 3;
  EXPECT_THROW(plan_layout(spec), InputError);
  spec = campaign_spec();
  spec.tasks[0].input.material.k_n_dyn_cm = 2e5;
  EXPECT_THROW(plan_layout(spec), InputError);
  // Nothing is created when the layout is refused.
  const std::string path = scratch("refused_layout.h5").string();
  EXPECT_THROW(StoreWriter::create(path, spec), InputError);
  EXPECT_FALSE(fs::exists(path));
}

TEST(StoreWriter, ZeroContactCapacityAndAutoN) {
  const std::string path = scratch("no_contacts.h5").string();
  TaskInput in = input(7, 3.01, kAutoN, 5, 3, 3);
  in.run.contact_sample_per_rod = 0;
  StoreLayoutSpec spec;
  spec.kind = "task";
  spec.beds.push_back(bed_slot(small_bed()));
  spec.tasks.push_back(slot_of("t", in));
  const TaskResult res = run_task(small_bed(), in);
  {
    StoreWriter w = StoreWriter::create(path, spec);
    EXPECT_EQ(w.info().tasks[0].input.n, 5);  // auto resolved at creation
    w.write_task(0, res);
    w.close();
  }
  StoreReader rd(path);
  EXPECT_EQ(rd.info().contact_capacity_total, 0);
  expect_same_result(rd.read_task(0), res);
}

TEST(StoreBeds, BedFileRoundTripIsBitExact) {
  const Bed& bed = small_bed();
  const std::string path = scratch("bed.h5").string();
  const Material mat;
  write_bed_h5(bed, path, &mat);
  const Bed b = read_bed_h5(path);
  EXPECT_EQ(b.id, bed.id);
  EXPECT_EQ(b.origin, bed.origin);
  EXPECT_SAME(b.box.Lx_d_L, bed.box.Lx_d_L);
  EXPECT_SAME(b.box.Ly_d_L, bed.box.Ly_d_L);
  EXPECT_SAME(b.box.Lz_d_L, bed.box.Lz_d_L);
  ASSERT_EQ(b.size(), bed.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_SAME(b.x[i], bed.x[i]);
    EXPECT_SAME(b.y[i], bed.y[i]);
    EXPECT_SAME(b.z[i], bed.z[i]);
    EXPECT_SAME(b.d[i], bed.d[i]);
  }
  const BedProtocol &p = b.protocol, &q = bed.protocol;
  EXPECT_EQ(p.seed, q.seed);
  EXPECT_EQ(p.n_bed, q.n_bed);
  EXPECT_SAME(p.phi_initial, q.phi_initial);
  EXPECT_SAME(p.aspect_x, q.aspect_x);
  EXPECT_SAME(p.aspect_y, q.aspect_y);
  EXPECT_SAME(p.aspect_z, q.aspect_z);
  EXPECT_SAME(p.strain_compress, q.strain_compress);
  EXPECT_SAME(p.phi_max, q.phi_max);
  EXPECT_SAME(p.strain_decompress, q.strain_decompress);
  EXPECT_SAME(p.phi_final, q.phi_final);
  EXPECT_SAME(p.dt_fraction, q.dt_fraction);
  EXPECT_SAME(p.gamma_b_fraction, q.gamma_b_fraction);
  EXPECT_EQ(p.affine, q.affine);
  EXPECT_SAME(p.relax_ke_pe_ratio, q.relax_ke_pe_ratio);
  EXPECT_EQ(p.max_relax_steps, q.max_relax_steps);
  // Statistics stored with it equal a fresh computation.
  const BedStats s = read_bed_stats_h5(path), t = compute_bed_stats(bed);
  EXPECT_EQ(s.n, t.n);
  EXPECT_SAME(s.phi, t.phi);
  EXPECT_SAME(s.r_max, t.r_max);
  EXPECT_EQ(s.g_r, t.g_r);
  EXPECT_EQ(s.g_r_centres, t.g_r_centres);
  EXPECT_SAME(s.g_peak_r, t.g_peak_r);
  EXPECT_SAME(s.g_peak, t.g_peak);
  EXPECT_EQ(s.nn_gap, t.nn_gap);
  EXPECT_EQ(s.nn_distance, t.nn_distance);
  EXPECT_SAME(s.median_nn_gap, t.median_nn_gap);
  EXPECT_SAME(s.median_nn_distance, t.median_nn_distance);
  EXPECT_SAME(s.gap_hist_lo, t.gap_hist_lo);
  EXPECT_SAME(s.gap_hist_width, t.gap_hist_width);
  EXPECT_EQ(s.gap_hist, t.gap_hist);
  EXPECT_SAME(s.max_overlap, t.max_overlap);
  EXPECT_EQ(s.overlapping_pairs, t.overlapping_pairs);
  // A polydisperse, imported-style bed too.
  Bed poly = bed;
  poly.origin = "import:test";
  poly.id = "poly";
  for (std::size_t i = 0; i < poly.size(); ++i)
    poly.d[i] = 0.9 + 0.2 * static_cast<double>(i % 3) / 2.0;
  write_bed_h5(poly, path);
  const Bed pb = read_bed_h5(path);
  EXPECT_EQ(pb.origin, "import:test");
  EXPECT_EQ(pb.d, poly.d);
}

TEST(StoreBeds, BedsAreReadFromStoresToo) {
  const std::string path = write_campaign("bed_in_store.h5");
  const Bed b = read_bed_h5(path);
  EXPECT_EQ(b.id, small_bed().id);
  EXPECT_EQ(b.x, small_bed().x);
  EXPECT_THROW(read_bed_h5(path, "nosuchbed"), InputError);
}

TEST(StoreBeds, AnUnwrittenBedIsRefused) {
  const std::string path = scratch("bed_unwritten.h5").string();
  {
    StoreWriter w = StoreWriter::create(path, campaign_spec());
    EXPECT_EQ(w.verify_bed(0).state, TaskState::Pending);
    w.close();
  }
  EXPECT_THROW(read_bed_h5(path), RuntimeFailure);
}

TEST(StoreOpen, RefusesForeignAndIncompatibleFiles) {
  const std::string text = scratch("not_h5.txt").string();
  std::ofstream(text) << "box 1 1 1\n";
  EXPECT_THROW(StoreReader{text}, InputError);
  EXPECT_THROW(StoreReader{scratch("does_not_exist.h5").string()}, InputError);  // missing: exit 2
  // An HDF5 file that is not a store.
  const std::string other = scratch("other.h5").string();
  H5Fclose(H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  try {
    StoreReader r(other);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a rodperc store"), std::string::npos);
  }
  // A store of another format version.
  const std::string path = write_campaign("old_version.h5");
  {
    RawFile raw(path);
    hid_t a = H5Aopen(raw.f, "format_version", H5P_DEFAULT);
    const std::int64_t v = kStoreFormatVersion + 1;
    H5Awrite(a, H5T_NATIVE_INT64, &v);
    H5Aclose(a);
  }
  try {
    StoreWriter w = StoreWriter::open(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format version"), std::string::npos) << e.what();
  }
  // A bed file is not a store (and a store's message says so).
  const std::string bedfile = scratch("bed_only.h5").string();
  write_bed_h5(small_bed(), bedfile);
  EXPECT_THROW(StoreReader{bedfile}, InputError);
  // Beds of format 2 files still load (the /beds layout did not change in 3); other versions not.
  for (const std::int64_t v :
       {std::int64_t{2}, std::int64_t{1}, std::int64_t{kStoreFormatVersion + 1}}) {
    {
      RawFile raw(bedfile);
      hid_t a = H5Aopen(raw.f, "format_version", H5P_DEFAULT);
      H5Awrite(a, H5T_NATIVE_INT64, &v);
      H5Aclose(a);
    }
    if (v == 2)
      EXPECT_EQ(read_bed_h5(bedfile).id, small_bed().id);
    else
      EXPECT_THROW(read_bed_h5(bedfile), InputError) << v;
  }
}

namespace {
herr_t collect_datasets(hid_t, const char* name, const H5O_info_t* info, void* data) {
  if (info->type == H5O_TYPE_DATASET) static_cast<std::set<std::string>*>(data)->insert(name);
  return 0;
}
}  // namespace

TEST(StoreDocs, EveryDatasetIsDocumented) {
  const std::string path = write_campaign("docs.h5");
  std::set<std::string> names;
  {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, collect_datasets, &names);
    H5Fclose(f);
  }
  std::ifstream in(std::string(RODPERC_SOURCE_DIR) + "/docs/store_layout.md");
  ASSERT_TRUE(in) << "docs/store_layout.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::string bed_prefix = "beds/" + small_bed().id + "/";
  ASSERT_GT(names.size(), 60u);
  for (std::string n : names) {
    if (n.rfind(bed_prefix, 0) == 0) n = "beds/<bed_id>/" + n.substr(bed_prefix.size());
    if (n.rfind("meta/", 0) == 0) n = "meta/<name>";
    EXPECT_NE(doc.find("/" + n + "`"), std::string::npos)
        << "/" << n << " is not in docs/store_layout.md";
  }
}
