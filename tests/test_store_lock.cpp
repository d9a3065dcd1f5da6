// The writer lock of a store (store_lock.hpp): one writer, through any name of the file; the
// space checks (space.hpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "scratch_dir.hpp"
#include "store/space.hpp"
#include "store/store_lock.hpp"

using namespace rodperc;
using namespace rodperc::store;

namespace {
std::string p(const std::string& name) {
  return rodperc::testing::scratch_in("lock", name).string();
}
}  // namespace

TEST(StoreLock, SecondWriterIsRefusedNamingTheHolder) {
  const std::string s = p("a.h5");
  StoreLock first = StoreLock::acquire(s, "sweep");
  EXPECT_TRUE(first.held());
  try {
    StoreLock second = StoreLock::acquire(s, "index");
    FAIL() << "a second writer got the lock";
  } catch (const RuntimeFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("is being written by rodperc sweep"), std::string::npos) << m;
    EXPECT_NE(m.find("pid " + std::to_string(getpid())), std::string::npos) << m;
    EXPECT_NE(m.find("since 20"), std::string::npos) << m;
  }
  EXPECT_NE(StoreLock::holder(s).find("rodperc sweep"), std::string::npos);
  first.release();
  EXPECT_EQ(StoreLock::holder(s), "");
  StoreLock again = StoreLock::acquire(s, "index");  // free once released
  EXPECT_TRUE(again.held());
}

TEST(StoreLock, ALockDiesWithItsProcess) {
  const std::string s = p("b.h5");
  const pid_t child = fork();
  if (child == 0) {
    StoreLock l = StoreLock::acquire(s, "sweep");
    _exit(0);  // no release: the kernel drops the lock with the process
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(StoreLock::holder(s), "");
  StoreLock l = StoreLock::acquire(s, "sweep");  // the stale record does not matter
  EXPECT_TRUE(l.held());
}

TEST(Space, RequireSpaceNamesTheNeedAndTheFreeBytes) {
  setenv("RODPERC_TEST_FREE_BYTES", "1000", 1);
  try {
    require_space(p("c.h5"), 5000, 5000, "store c.h5");
    FAIL() << "5000 bytes fitted into 1000";
  } catch (const RuntimeFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("store c.h5 needs 5.0 kB (5000 bytes)"), std::string::npos) << m;
    EXPECT_NE(m.find("1000 bytes) free"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(require_space(p("c.h5"), 500, 500, "store c.h5"));
  unsetenv("RODPERC_TEST_FREE_BYTES");
}

TEST(Space, ReserveFileAllocatesTheBlocks) {
  const std::string f = p("sparse.bin");
  {
    std::ofstream os(f, std::ios::binary);
    os.seekp(1 << 20);
    os.put('x');
  }
  EXPECT_TRUE(reserve_file(f, (1 << 20) + 1, "test"));
  struct stat st {};
  ASSERT_EQ(stat(f.c_str(), &st), 0);
  EXPECT_GE(static_cast<long long>(st.st_blocks) * 512, 1 << 20);
}

TEST(StoreLock, FollowsTheFileNotItsName) {
  namespace fs = std::filesystem;
  const std::string s = p("real.h5");
  { std::ofstream(s) << "store"; }
  const std::string link = p("link.h5");
  fs::create_symlink(s, link);
  const std::string hard = p("hard.h5");
  fs::create_hard_link(s, hard);
  fs::create_directories(p("sub"));
  const std::string dotdot = p("sub") + "/../real.h5";
  StoreLock held = StoreLock::acquire(s, "sweep");
  EXPECT_EQ(StoreLock::lock_path(link), StoreLock::lock_path(s));
  for (const std::string& other : {link, dotdot}) {
    try {
      StoreLock second = StoreLock::acquire(other, "index");
      FAIL() << "a writer through " << other << " got the lock";
    } catch (const RuntimeFailure& e) {
      EXPECT_NE(std::string(e.what()).find("is being written by rodperc sweep"), std::string::npos)
          << e.what();
    }
    EXPECT_NE(StoreLock::holder(other).find("rodperc sweep"), std::string::npos);
  }
  try {
    StoreLock second = StoreLock::acquire(hard, "index");
    FAIL() << "a writer through a hard link got the lock";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("hard link"), std::string::npos) << e.what();
  }
  held.release();
  StoreLock again = StoreLock::acquire(hard, "index");
  EXPECT_TRUE(again.held());
}

TEST(StoreLock, AStoreCreatedUnderTheLockIsAttached) {
  namespace fs = std::filesystem;
  const std::string s = p("created.h5");
  StoreLock held = StoreLock::acquire(s, "sweep");  // no store yet
  { std::ofstream(s) << "store"; }
  held.attach(s);
  const std::string hard = p("created_hard.h5");
  fs::create_hard_link(s, hard);
  EXPECT_THROW(StoreLock::acquire(hard, "index"), RuntimeFailure);
}

TEST(StoreLock, APlantedLockLinkIsRefusedNotFollowed) {
  namespace fs = std::filesystem;
  const std::string s = p("pend.h5");
  { std::ofstream(s) << "precious store"; }
  fs::create_symlink(s, s + ".lock");
  try {
    StoreLock l = StoreLock::acquire(s, "sweep");
    FAIL() << "the lock followed a link";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
  }
  std::ifstream in(s);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "precious store");
  fs::remove(s + ".lock");
  fs::create_directory(s + ".lock");
  EXPECT_THROW(StoreLock::acquire(s, "sweep"), std::exception);
}
