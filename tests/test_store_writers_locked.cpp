// One writer per store, at the library's door: every writer the library offers, called
// directly (not through the CLI, which looks for a holder first) while another writer holds
// the file's lock, is refused with the holder's line and leaves the file byte for byte. Each
// call is then repeated with the lock released and must succeed, so a refusal for any other
// reason cannot pass for the lock's.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "core/error.hpp"
#include "core/table.hpp"
#include "pores/pore_network.hpp"
#include "scratch_dir.hpp"
#include "store/bed_file.hpp"
#include "store/hdf5_output.hpp"
#include "store/index_io.hpp"
#include "store/pores_io.hpp"
#include "store/store.hpp"
#include "store/store_lock.hpp"
#include "task_input.hpp"

using namespace rodperc;
using namespace rodperc::store;

namespace {

std::string scratch(const std::string& name) {
  return rodperc::testing::scratch_in("writers_locked", name).string();
}

const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 200, Material{});
  return bed;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A campaign store of one pending task with its bed written.
std::string make_store(const std::string& name) {
  StoreLayoutSpec spec;
  spec.beds.push_back(bed_slot(small_bed()));
  TaskSlot s;
  s.id = "a";
  s.input = rodperc::testing::task_input(7, 3.01, 5, 1, 2, 3);
  spec.tasks.push_back(s);
  const std::string path = scratch(name);
  StoreWriter w = StoreWriter::create(path, spec);
  w.write_bed(0, small_bed(), compute_bed_stats(small_bed()));
  w.close();
  return path;
}

std::vector<rodperc::Table> one_table() {
  rodperc::Table t;
  t.name = "groups";
  t.description = "a table of the test";
  t.add("x", rodperc::Column::Kind::F64, "1", "a value");
  t.resize(2);
  t.set("x", 0, 1.5);
  t.set("x", 1, 2.5);
  return {t};
}

// Runs `write` while another writer holds the lock of `locked` (the file itself or another
// name of it): refused naming the holder, `file` unchanged; then without the lock: it
// succeeds and changes `file`.
template <class F>
void expect_refused_while_locked(const std::string& locked, const std::string& file, F write) {
  const std::string before = bytes_of(file);
  ASSERT_FALSE(before.empty());
  {
    StoreLock holder = StoreLock::acquire(locked, "sweep");
    try {
      write();
      ADD_FAILURE() << "written while another writer held the lock";
    } catch (const RuntimeFailure& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("is being written by rodperc sweep"), std::string::npos) << m;
    }
    EXPECT_EQ(bytes_of(file), before) << "the file changed under the holder's lock";
  }
  write();  // the lock released: the same call is a valid write
  EXPECT_NE(bytes_of(file), before);
}

TEST(WritersLocked, WriteIndexIsRefusedWhileAnotherWriterHoldsTheStore) {
  const std::string s = make_store("index.h5");
  expect_refused_while_locked(s, s, [&] { write_index(s, one_table(), IndexSummary{}); });
  EXPECT_TRUE(has_index(s));
}

TEST(WritersLocked, WritePoresGroupIsRefusedWhileAnotherWriterHoldsTheStore) {
  const std::string s = make_store("pores.h5");
  const std::string bed_id = bed_ids_h5(s).at(0);
  pores::PoreNetwork net;
  PoresRecord rec;
  rec.network = &net;
  expect_refused_while_locked(s, s, [&] { write_pores_group(s, bed_id, rec); });
}

TEST(WritersLocked, ABedFileReplacedWithForceIsRefusedWhileLocked) {
  const std::string b = scratch("bed.h5");
  write_bed_h5(small_bed(), b);
  const Bed other = make_bed_for_seed(2, 200, Material{});
  expect_refused_while_locked(b, b, [&] {
    write_bed_h5(other, OutputRequest{b, "bed", "--out", true, {}, {}});
  });
}

TEST(WritersLocked, AnIndexFileReplacedWithForceIsRefusedWhileLocked) {
  const std::string s = make_store("for_index_file.h5");
  const std::string out = scratch("index_file.h5");
  write_index_file(OutputRequest{out, "index", "--out", false, {}, {}}, s, one_table(),
                   IndexSummary{});
  IndexSummary other;
  other.tasks_used = 7;
  expect_refused_while_locked(out, out, [&] {
    write_index_file(OutputRequest{out, "index", "--out", true, {}, {}}, s, one_table(), other);
  });
}

TEST(WritersLocked, AnHdf5OutputThroughALinkMeetsTheLockOfItsTarget) {
  // The lock follows the file: the holder locked the file's real name, the writer goes
  // through a symbolic link to its folder.
  const std::string b = scratch("linked_bed.h5");
  write_bed_h5(small_bed(), b);
  const std::string dir_link = scratch("dir_link");
  std::filesystem::create_directory_symlink(std::filesystem::path(b).parent_path(), dir_link);
  const std::string via = dir_link + "/linked_bed.h5";
  const Bed other = make_bed_for_seed(3, 200, Material{});
  expect_refused_while_locked(b, b, [&] {
    write_bed_h5(other, OutputRequest{via, "bed", "--out", true, {}, {}});
  });
}

TEST(WritersLocked, ANewHdf5OutputNeedsNoLockButAReplacementTakesIt) {
  // A new file has no other writer to meet; once it exists, replacing it locks it for the
  // time of the write, so a second replacement at that moment is refused.
  const std::string b = scratch("replace.h5");
  write_bed_h5(small_bed(), b);
  Hdf5Output first(OutputRequest{b, "bed", "--out", true, {}, {}});
  EXPECT_NE(StoreLock::holder(b).find("rodperc bed --force"), std::string::npos);
  EXPECT_THROW(Hdf5Output(OutputRequest{b, "bed", "--out", true, {}, {}}), RuntimeFailure);
}

TEST(WritersLocked, ACampaignStoreIsNeverReplacedNotEvenWithForce) {
  // Nothing a single command writes stands in for a campaign's results: a bed or an index
  // file with --force onto a store is refused before anything is written, lock or not.
  const std::string s = make_store("campaign.h5");
  const std::string before = bytes_of(s);
  try {
    write_bed_h5(small_bed(), s);
    ADD_FAILURE() << "a bed file replaced a campaign store";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a campaign store"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_index_file(OutputRequest{s, "index", "--out", true, {}, {}}, s, one_table(),
                                IndexSummary{}),
               InputError);
  EXPECT_EQ(bytes_of(s), before);
}

TEST(WritersLocked, AChangeInPlaceWithoutRoomLeavesTheStoreByteForByte) {
  // The space is checked before anything is written (docs/errors.md: `index` without room):
  // with a disk that has 1000 bytes free, the index and the pores group are refused.
  const std::string s = make_store("no_room.h5");
  const std::string before = bytes_of(s);
  const std::string bed_id = bed_ids_h5(s).at(0);
  pores::PoreNetwork net;
  PoresRecord rec;
  rec.network = &net;
  setenv("RODPERC_TEST_FREE_BYTES", "1000", 1);
  EXPECT_THROW(write_index(s, one_table(), IndexSummary{}), RuntimeFailure);
  EXPECT_THROW(write_pores_group(s, bed_id, rec), RuntimeFailure);
  unsetenv("RODPERC_TEST_FREE_BYTES");
  EXPECT_EQ(bytes_of(s), before);
  EXPECT_FALSE(has_index(s));
}

TEST(WritersLocked, ALockFileThatIsNotARegularFileIsRefused) {
  // A pipe planted at STORE.lock opens read-write without blocking, so only the type check
  // stands between it and a writer that would lock nothing another process can see.
  const std::string s = make_store("fifo.h5");
  const std::string lock = StoreLock::lock_path(s);
  ASSERT_EQ(::mkfifo(lock.c_str(), 0600), 0);
  try {
    StoreLock l = StoreLock::acquire(s, "sweep");
    ADD_FAILURE() << "a pipe was taken for the lock file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_index(s, one_table(), IndexSummary{}), InputError);
  EXPECT_FALSE(has_index(s));
  std::filesystem::remove(lock);
}

TEST(WritersLocked, ADamagedHdf5FileIsNeverReplacedButASingleTaskStoreIs) {
  // An HDF5 file rodperc cannot open may be a damaged store: never replaced, not even with
  // --force. The single-task store of `rodperc run` is an output like a bed file: replaced
  // with --force.
  const std::string damaged = scratch("damaged.h5");
  write_bed_h5(small_bed(), damaged);
  {
    std::string b = bytes_of(damaged);
    b.resize(600);  // the signature and a torn superblock
    std::ofstream(damaged, std::ios::binary | std::ios::trunc) << b;
  }
  const std::string before = bytes_of(damaged);
  try {
    write_bed_h5(small_bed(), damaged);
    ADD_FAILURE() << "a damaged HDF5 file was replaced";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes_of(damaged), before);

  StoreLayoutSpec spec;
  spec.kind = "task";
  spec.beds.push_back(bed_slot(small_bed()));
  TaskSlot s;
  s.id = "a";
  s.input = rodperc::testing::task_input(7, 3.01, 5, 1, 2, 3);
  spec.tasks.push_back(s);
  const std::string task = scratch("task.h5");
  StoreWriter::create(task, spec).close();
  const std::string task_before = bytes_of(task);
  write_bed_h5(small_bed(), task);  // with --force (the library call)
  EXPECT_NE(bytes_of(task), task_before);
}

}  // namespace
