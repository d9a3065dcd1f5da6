// The /index group of a store (src/store/index_io) and `rodperc index` on a store: written,
// replaced and read back without touching the task data; refusals of what is not a store or not
// finished (moved here from test_index_fits.cpp, which keeps the fits).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "index/campaign_index.hpp"
#include "index_fixtures.hpp"
#include "scratch_dir.hpp"
#include "store/index_io.hpp"
#include "store/store.hpp"

using namespace rodperc;
using namespace rodperc::index;
using rodperc::testing::campaign;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return rodperc::testing::scratch_in("index", name); }

}  // namespace

// ---- /index in a store ----

namespace {
std::string synthetic_store(const std::string& name, int pending) {
  const std::string path = scratch(name).string();
  store::StoreLayoutSpec spec;
  spec.kind = "campaign";
  store::BedSlot b;
  b.id = "synthetic-bed";
  b.n_spheres = 1;
  spec.beds.push_back(b);
  const auto& res = campaign().results;
  for (std::size_t i = 0; i < 4; ++i) {
    store::TaskSlot s;
    s.id = "t" + std::to_string(i);
    s.input = res[i + 2].input;
    spec.tasks.push_back(s);
  }
  store::StoreWriter w = store::StoreWriter::create(path, spec);
  for (int i = 0; i < 4 - pending; ++i) w.write_task(i, res[static_cast<std::size_t>(i) + 2]);
  w.close();
  return path;
}

// The index into the store at `path`, with the summary rodperc index records.
void write_index(const std::string& path, const StoreIndex& idx) {
  store::IndexSummary sum;
  sum.index_version = kIndexVersion;
  sum.tasks_used = idx.tasks_used;
  sum.tasks_excluded = idx.tasks_excluded;
  sum.unfitted = static_cast<std::int64_t>(idx.unfitted.size());
  sum.R_p = idx.params.R_p;
  store::write_index(path, idx.tables, sum);
}
}  // namespace

TEST(IndexStore, WritesReplacesAndReadsTheIndexGroupOnly) {
  const std::string path = synthetic_store("index.h5", 0);
  std::vector<TaskResult> four(campaign().results.begin() + 2, campaign().results.begin() + 6);
  StoreIndex idx = build_index(four);
  write_index(path, idx);
  ASSERT_TRUE(store::has_index(path));
  std::vector<Table> back = store::read_index(path);
  ASSERT_EQ(back.size(), idx.tables.size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    const Table& a = idx.tables[k];
    const Table& b = back[k];
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.rows, b.rows) << a.name;
    ASSERT_EQ(a.columns.size(), b.columns.size()) << a.name;
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      const Column& x = a.columns[c];
      const Column& y = b.columns[c];
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.width, y.width) << x.name;
      EXPECT_EQ(x.units, y.units) << x.name;
      EXPECT_EQ(x.family, y.family) << x.name;
      EXPECT_EQ(x.i, y.i) << x.name;
      EXPECT_EQ(x.s, y.s) << x.name;
      ASSERT_EQ(x.f.size(), y.f.size()) << x.name;
      for (std::size_t q = 0; q < x.f.size(); ++q)
        if (!(std::isnan(x.f[q]) && std::isnan(y.f[q]))) EXPECT_EQ(x.f[q], y.f[q]) << x.name;
    }
  }
  EXPECT_DOUBLE_EQ(store::index_attr_number(path, "R_p"), 4.5);
  // Re-running replaces the group.
  IndexParams p;
  p.R_p = 4.0;
  write_index(path, build_index(four, p));
  EXPECT_DOUBLE_EQ(store::index_attr_number(path, "R_p"), 4.0);
  EXPECT_EQ(store::read_index(path).size(), idx.tables.size());
  // The task data are untouched: every task still verifies.
  store::StoreReader rd(path);
  for (const store::TaskStatus& st : rd.verify_all())
    EXPECT_EQ(st.state, store::TaskState::Done) << st.detail;
}

TEST(IndexStore, RefusesWhatIsNotAStore) {
  const std::string path = scratch("not_a_store.h5").string();
  {
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("hello", f);
    std::fclose(f);
  }
  EXPECT_THROW(write_index(path, build_index(std::vector<TaskResult>{})), InputError);
  EXPECT_THROW(store::read_index(synthetic_store("no_index.h5", 0)), InputError);
}

#ifdef RODPERC_BIN
namespace {
int run_cli(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(RODPERC_BIN) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string s;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) s.append(buf, n);
  const int st = pclose(p);
  if (out) *out = s;
  return WEXITSTATUS(st);
}
}  // namespace

TEST(IndexCli, RefusesUnfinishedStoresUnlessPartialAndWritesCsv) {
  const std::string path = synthetic_store("partial.h5", 1);
  std::string out;
  EXPECT_EQ(run_cli("index " + path, &out), 2) << out;
  EXPECT_NE(out.find("unfinished"), std::string::npos) << out;
  EXPECT_FALSE(store::has_index(path));
  const std::string csv = scratch("csv").string();
  EXPECT_EQ(run_cli("index " + path + " --partial --csv " + csv, &out), 0) << out;
  EXPECT_TRUE(store::has_index(path));
  for (const char* f :
       {"tasks.csv", "groups.csv", "groups_n.csv", "critical.csv", "excluded.csv", "unfitted.csv",
        "groups_zbar.csv", "groups_stop.csv", "groups_trapfrac.csv"})
    EXPECT_TRUE(fs::exists(fs::path(csv) / f)) << f;
  const std::vector<Table> back = store::read_index(path);
  std::size_t unfitted_main = 0;
  for (const Table& t : back) {
    if (t.name == "excluded") {
      ASSERT_EQ(t.rows, 1u);
      EXPECT_EQ(t.find("state")->s[0], "pending");
    }
    if (t.name == "unfitted")
      for (std::size_t i = 0; i < t.rows; ++i)
        unfitted_main += t.find("table")->s[i] == "groups" || t.find("table")->s[i] == "critical";
  }
  // What could not be computed: one line by default, every entry with --verbose.
  ASSERT_GT(unfitted_main, 0u);
  auto count = [](const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(run_cli("index " + path + " --partial --csv " + csv + " --force", &out), 0) << out;
  EXPECT_EQ(count(out, "\n  groups ") + count(out, "\n  critical "), 0u) << out;
  EXPECT_NE(out.find("--verbose lists them"), std::string::npos) << out;
  EXPECT_EQ(run_cli("index " + path + " --partial --csv " + csv + " --force --verbose", &out), 0)
      << out;
  EXPECT_EQ(count(out, "\n  groups ") + count(out, "\n  critical "), unfitted_main) << out;
}
#endif
