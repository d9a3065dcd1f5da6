// The writer lock of a store (store_lock.hpp), the space checks (space.hpp) and the liveness
// of temporary outputs (atomic_file.hpp): issue 9.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "core/error.hpp"
#include "scratch_dir.hpp"
#include "store/atomic_file.hpp"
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

TEST(TempPath, LeftoversOfDeadWritersAreRemovedLiveOnesKept) {
  const std::string out = p("out.h5");
  { std::ofstream(out + ".tmp-DEADAA") << "x"; }  // a killed run's leftover: nobody locks it
  TempPath live(out);                             // removes it, and locks its own
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp-DEADAA"));
  TempPath second(out);  // must not remove the live one
  EXPECT_TRUE(std::filesystem::exists(live.path()));
  EXPECT_TRUE(std::filesystem::exists(second.path()));
}
