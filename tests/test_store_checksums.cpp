// The completion record and the rods' checksums cover every byte they claim to: for every
// hashed field of the schema, a flip of the first or the last byte of one task's slice, or of
// one rod's rows, makes the task corrupt (and the rod unverified); flipping it back restores
// it. A checksum that skips the edge of a field (an off-by-one in a length) fails here, where
// a flip in the middle of a slice would not notice.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "scratch_dir.hpp"
#include "store/schema.hpp"
#include "store/store.hpp"
#include "task_input.hpp"

using namespace rodperc;
using namespace rodperc::store;
using schema::Span;
namespace fs = std::filesystem;

namespace {

const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 300, Material{});
  return bed;
}

// Row 0: 6 rods that trap (contact points, so the contact slots hold data), 4 of them traced
// (rows of /trace for some rods only); row 1: a neighbour; row 2: failed without data.
struct Fixture {
  TaskResult trapping, neighbour;
  std::string path;
};

const Fixture& fixture() {
  static const Fixture fx = [] {
    Fixture x;
    TaskInput a = rodperc::testing::task_input(5, 5, 5, 2, 6, 30);
    a.run.trace_rods = 4;
    x.trapping = run_task(small_bed(), a);
    TaskInput b = rodperc::testing::task_input(7, 3.01, 5, 1, 3, 6);
    x.neighbour = run_task(small_bed(), b);
    StoreLayoutSpec spec;
    spec.beds.push_back(bed_slot(small_bed()));
    const TaskInput c = rodperc::testing::task_input(7, 2, 5, 9, 2, 3);
    for (const auto& [id, in] :
         {std::pair<std::string, TaskInput>{"trapping", a}, {"neighbour", b}, {"refused", c}}) {
      TaskSlot s;
      s.id = id;
      s.input = in;
      spec.tasks.push_back(s);
    }
    x.path = rodperc::testing::scratch_in("checksums", "store.h5").string();
    StoreWriter w = StoreWriter::create(x.path, spec);
    w.write_bed(0, small_bed(), compute_bed_stats(small_bed()));
    w.write_task(0, x.trapping);
    w.write_task(1, x.neighbour);
    w.mark_failed(2, "refused by the test");
    w.close();
    return x;
  }();
  return fx;
}

// Where a dataset's elements lie in the file (contiguous storage) and how wide a row is.
struct Place {
  haddr_t offset = HADDR_UNDEF;
  std::size_t elem = 0, cols = 1;
};

Place place_of(const std::string& path, const std::string& dset) {
  Place p;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, dset.c_str(), H5P_DEFAULT);
  p.offset = H5Dget_offset(d);
  hid_t t = H5Dget_type(d);
  p.elem = H5Tget_size(t);
  hid_t s = H5Dget_space(d);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(s, dims, nullptr);
  if (rank == 2) p.cols = static_cast<std::size_t>(dims[1]);
  H5Sclose(s);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
  return p;
}

void flip_byte(const std::string& path, std::uint64_t at) {
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  unsigned char b = 0;
  ASSERT_EQ(::pread(fd, &b, 1, static_cast<off_t>(at)), 1);
  b ^= 0xA5;
  ASSERT_EQ(::pwrite(fd, &b, 1, static_cast<off_t>(at)), 1);
  ::close(fd);
}

// The hashed byte range [first, last] of rows [r0, r1) of a field whose rows hold `used`
// hashed elements (all of them but for trajectories: the task's samples, not the padding).
struct Range {
  std::uint64_t first, last;
};
Range rows_range(const Place& p, std::size_t r0, std::size_t r1, std::size_t used) {
  return {p.offset + r0 * p.cols * p.elem, p.offset + ((r1 - 1) * p.cols + used) * p.elem - 1};
}

std::int64_t contact_slot(const TaskLayout& t) { return t.contact_capacity / t.n_rods; }

// The task's slice of field f, and the rows of its rod k (empty for a per-task field).
struct Slices {
  Range task{};
  bool has_rod = false;
  Range rod{};
};

Slices slices_of(const schema::Field& f, const Place& p, int row, const TaskLayout& t,
                 std::size_t max_samples, int k) {
  Slices s;
  const std::size_t ro = static_cast<std::size_t>(t.rod_offset), n = t.n_rods;
  const std::size_t ns = static_cast<std::size_t>(t.n_samples);
  switch (f.span) {
    case Span::Task:
      s.task = rows_range(p, row, row + 1, p.cols);
      break;
    case Span::Rod:
      s.task = rows_range(p, ro, ro + n, p.cols);
      s.rod = rows_range(p, ro + k, ro + k + 1, p.cols);
      s.has_rod = true;
      break;
    case Span::Traj:
      EXPECT_EQ(p.cols, max_samples);
      s.task = rows_range(p, ro, ro + n, ns);
      s.rod = rows_range(p, ro + k, ro + k + 1, ns);
      s.has_rod = true;
      break;
    case Span::Trace: {
      const std::size_t to = static_cast<std::size_t>(t.trace_offset);
      s.task = rows_range(p, to, to + static_cast<std::size_t>(t.n_trace), ns);
      s.rod = rows_range(p, to + k, to + k + 1, ns);
      s.has_rod = true;
      break;
    }
    case Span::Contact: {
      const std::size_t co = static_cast<std::size_t>(t.contact_offset),
                        cs = static_cast<std::size_t>(contact_slot(t));
      s.task = rows_range(p, co, co + n * cs, p.cols);
      s.rod = rows_range(p, co + k * cs, co + (k + 1) * cs, p.cols);
      s.has_rod = true;
      break;
    }
  }
  return s;
}

// Flips the byte, expects the task corrupt (and, for a rod's byte, that rod alone unverified),
// flips it back and expects the task verified again.
void expect_flip_detected(const std::string& path, int row, std::uint64_t at, int rod,
                          const std::string& what) {
  SCOPED_TRACE(what + " (byte " + std::to_string(at) + ")");
  const int n_rods = StoreReader(path).info().tasks[row].n_rods;
  flip_byte(path, at);
  {
    StoreReader rd(path);
    const TaskStatus st = rd.verify_task(row);
    EXPECT_EQ(st.state, TaskState::Corrupt) << to_string(st.state);
    EXPECT_EQ(rd.verify_task(1 - row).state, TaskState::Done);  // the neighbour
    if (rod >= 0) {
      std::vector<char> want(static_cast<std::size_t>(n_rods), 1);
      want[static_cast<std::size_t>(rod)] = 0;
      EXPECT_EQ(rd.verify_rods(row), want);
    }
  }
  flip_byte(path, at);
  StoreReader rd(path);
  EXPECT_EQ(rd.verify_task(row).state, TaskState::Done);
  EXPECT_EQ(rd.verify_rods(row), std::vector<char>(static_cast<std::size_t>(n_rods), 1));
}

TEST(StoreChecksums, TheFixtureHasDataInEverySpan) {
  const Fixture& fx = fixture();
  const TaskLayout t = StoreReader(fx.path).info().tasks[0];
  EXPECT_GT(fx.trapping.trapped_count(), 0);
  EXPECT_GT(fx.trapping.contact_points.size(), 0u);
  EXPECT_GT(t.n_trace, 1);
  EXPECT_LT(t.n_trace, t.n_rods);  // traced and untraced rods
  EXPECT_GT(contact_slot(t), 0);
}

TEST(StoreChecksums, EveryHashedFieldCoversTheFirstAndLastByteOfATasksSlice) {
  const Fixture& fx = fixture();
  const StoreInfo info = StoreReader(fx.path).info();
  const TaskLayout t = info.tasks[0];
  int tested = 0;
  for (const schema::Field& f : schema::result_fields()) {
    if (!f.hashed) continue;
    const Place p = place_of(fx.path, f.path);
    ASSERT_NE(p.offset, HADDR_UNDEF) << f.path;
    const Slices s = slices_of(f, p, 0, t, static_cast<std::size_t>(info.max_samples), 1);
    ASSERT_LE(s.task.first, s.task.last) << f.path;
    // A flip of the slice's first or last byte leaves every rod but the first or last one
    // (or none, for a per-task field) verified.
    const int last_rod = f.span == Span::Trace ? t.n_trace - 1 : t.n_rods - 1;
    expect_flip_detected(fx.path, 0, s.task.first, s.has_rod ? 0 : -1, f.path + ", first byte");
    expect_flip_detected(fx.path, 0, s.task.last, s.has_rod ? last_rod : -1,
                         f.path + ", last byte");
    ++tested;
  }
  EXPECT_GT(tested, 40);  // the schema's hashed fields, not a handful
}

TEST(StoreChecksums, EveryHashedPerRodFieldCoversTheFirstAndLastByteOfARodsRows) {
  const Fixture& fx = fixture();
  const StoreInfo info = StoreReader(fx.path).info();
  const TaskLayout t = info.tasks[0];
  int tested = 0;
  for (const schema::Field& f : schema::result_fields()) {
    if (!f.hashed || f.span == Span::Task) continue;
    const Place p = place_of(fx.path, f.path);
    const int k = 1;  // an inner rod: neither the slice's first nor its last
    ASSERT_LT(k, t.n_trace - 1);
    const Slices s = slices_of(f, p, 0, t, static_cast<std::size_t>(info.max_samples), k);
    ASSERT_TRUE(s.has_rod);
    expect_flip_detected(fx.path, 0, s.rod.first, k, f.path + ", rod 1, first byte");
    expect_flip_detected(fx.path, 0, s.rod.last, k, f.path + ", rod 1, last byte");
    ++tested;
  }
  EXPECT_GT(tested, 20);
}

TEST(StoreChecksums, ATaskFailedWithoutDataCoversItsStatusReasonAndVersion) {
  const Fixture& fx = fixture();
  int tested = 0;
  for (const schema::Field& f : schema::result_fields()) {
    if (f.path != "tasks/status" && f.path != "tasks/failure_reason" &&
        f.path != "tasks/code_version")
      continue;
    const Place p = place_of(fx.path, f.path);
    const Range r = rows_range(p, 2, 3, p.cols);
    for (const std::uint64_t at : {r.first, r.last}) {
      SCOPED_TRACE(f.path + " byte " + std::to_string(at));
      flip_byte(fx.path, at);
      EXPECT_EQ(StoreReader(fx.path).verify_task(2).state, TaskState::Corrupt);
      flip_byte(fx.path, at);
      EXPECT_EQ(StoreReader(fx.path).verify_task(2).state, TaskState::Failed);
    }
    ++tested;
  }
  EXPECT_EQ(tested, 3);
}

TEST(StoreChecksums, TheRecordsByteCountIsChecked) {
  // The record holds the number of bytes its checksum covers; a record whose count disagrees
  // with the layout is corrupt even when its checksum matches.
  const Fixture& fx = fixture();
  const Place p = place_of(fx.path, "tasks/completion");
  ASSERT_EQ(p.cols, 4u);
  ASSERT_EQ(p.elem, 8u);
  const std::uint64_t at = p.offset + (0 * 4 + 3) * 8;  // row 0, bytes (little-endian u64)
  flip_byte(fx.path, at);
  EXPECT_EQ(StoreReader(fx.path).verify_task(0).state, TaskState::Corrupt);
  flip_byte(fx.path, at);
  EXPECT_EQ(StoreReader(fx.path).verify_task(0).state, TaskState::Done);
}

TEST(StoreChecksums, RowsOutsideTheStoreAreRefused) {
  const Fixture& fx = fixture();
  StoreReader rd(fx.path);
  const int n = static_cast<int>(rd.info().tasks.size());
  EXPECT_NO_THROW(rd.verify_task(n - 1));
  EXPECT_THROW(rd.verify_task(n), InputError);
  EXPECT_THROW(rd.verify_task(-1), InputError);
  EXPECT_THROW(rd.verify_rods(n), InputError);
}

// Every per-rod dataset's rows of task `row`, as bytes.
std::vector<std::string> rod_rows(const std::string& path, int row) {
  const StoreInfo info = StoreReader(path).info();
  const TaskLayout& t = info.tasks[static_cast<std::size_t>(row)];
  std::vector<std::string> out;
  const int fd = ::open(path.c_str(), O_RDONLY);
  EXPECT_GE(fd, 0);
  for (const schema::Field& f : schema::result_fields()) {
    if (f.span == Span::Task) continue;
    if (f.span == Span::Trace && t.n_trace == 0) continue;
    const Place p = place_of(path, f.path);
    const Slices s = slices_of(f, p, row, t, static_cast<std::size_t>(info.max_samples), 0);
    std::string b(s.task.last + 1 - s.task.first, '\0');
    EXPECT_EQ(::pread(fd, b.data(), b.size(), static_cast<off_t>(s.task.first)),
              static_cast<ssize_t>(b.size()));
    out.push_back(f.path + ":" + b);
  }
  ::close(fd);
  return out;
}

TEST(StoreChecksums, AFailureWithoutDataLeavesTheSameBytesWhetherBlocksWereStoredOrNot) {
  // docs/store_layout.md: a task failed without data has every per-rod row padding and every
  // rod checksum zero, whether some of its blocks were stored before or not.
  const TaskInput in = rodperc::testing::task_input(7, 3.01, 5, 1, 4, 4);
  StoreLayoutSpec spec;
  spec.beds.push_back(bed_slot(small_bed()));
  TaskSlot slot;
  slot.id = "blocks";
  slot.input = in;
  spec.tasks.push_back(slot);
  const std::string plain = rodperc::testing::scratch_in("checksums", "failed_plain.h5").string();
  const std::string split = rodperc::testing::scratch_in("checksums", "failed_split.h5").string();
  {
    StoreWriter w = StoreWriter::create(plain, spec);
    w.mark_failed(0, "refused by the test");
    w.close();
  }
  {
    StoreWriter w = StoreWriter::create(split, spec);
    w.write_rods(0, 0, run_task(small_bed(), in, 0, 2));
    ASSERT_EQ(w.verify_rods(0), (std::vector<char>{1, 1, 0, 0}));
    ASSERT_NE(rod_rows(split, 0), rod_rows(plain, 0));  // the block is in the file
    w.mark_failed(0, "refused by the test");
    w.close();
  }
  EXPECT_EQ(StoreReader(split).verify_rods(0), std::vector<char>(4, 0));
  EXPECT_EQ(StoreReader(split).verify_task(0).state, TaskState::Failed);
  EXPECT_EQ(rod_rows(split, 0), rod_rows(plain, 0));
  // The rods' own marks are zero, not merely stale: a stale mark no longer verifies against
  // the padding, but the bytes of a failure must not depend on the blocks stored before it.
  for (const std::string& path : {plain, split}) {
    const Place p = place_of(path, "rods/checksum");
    const TaskLayout t = StoreReader(path).info().tasks[0];
    const Range r = rows_range(p, static_cast<std::size_t>(t.rod_offset),
                               static_cast<std::size_t>(t.rod_offset + t.n_rods), 1);
    std::string b(r.last + 1 - r.first, '\x01');
    const int fd = ::open(path.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::pread(fd, b.data(), b.size(), static_cast<off_t>(r.first)),
              static_cast<ssize_t>(b.size()));
    ::close(fd);
    EXPECT_EQ(b, std::string(b.size(), '\0')) << path;
  }
}

}  // namespace
