// Manifests: written atomically, read back to the same tasks, may be trimmed or split, and
// refuse entries whose values no longer match their ids.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "sweep/manifest.hpp"

namespace rodperc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ManifestTest : ::testing::Test {
  void SetUp() override {
    dir = fs::temp_directory_path() / ("rodperc_manifest_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    spec = SweepSpec::from_file(std::string(RODPERC_SOURCE_DIR) + "/sweeps/tiny.json");
    table = expand(spec);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Expects parse_manifest(text) to fail with a message starting with `path`.
  std::string refused(const json& j, const std::string& path) {
    try {
      parse_manifest(j.dump());
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "accepted";
    return "";
  }

  fs::path dir;
  SweepSpec spec;
  TaskTable table;
};

TEST_F(ManifestTest, RoundTrip) {
  const std::string file = (dir / "m.json").string();
  write_manifest(file, spec, table);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}),
            1);  // no temp left

  const Manifest m = read_manifest(file);
  EXPECT_TRUE(diff_specs(m.sweep, spec).empty());
  ASSERT_EQ(m.table.tasks.size(), table.tasks.size());
  for (std::size_t i = 0; i < table.tasks.size(); ++i) {
    EXPECT_EQ(m.table.tasks[i].id, table.tasks[i].id);
    EXPECT_EQ(m.table.tasks[i].index, table.tasks[i].index);
    EXPECT_EQ(m.table.tasks[i].bed.id, table.tasks[i].bed.id);
    EXPECT_EQ(m.table.tasks[i].est_rod_steps, table.tasks[i].est_rod_steps);
  }
  // Documented layout: one task per line, keys in the documented order.
  std::ifstream in(file);
  std::string line;
  int task_lines = 0;
  while (std::getline(in, line))
    if (line.find("{\"id\":") != std::string::npos) {
      ++task_lines;
      EXPECT_NE(line.find(R"(,"index":)"), std::string::npos);
      EXPECT_NE(line.find(R"(,"est_rod_steps":)"), std::string::npos);
    }
  EXPECT_EQ(task_lines, static_cast<int>(table.tasks.size()));
  const json j = json::parse(manifest_text(spec, table));
  EXPECT_EQ(j["rodperc_manifest"], 1);
  EXPECT_EQ(j["sweep"], spec.to_json());
  EXPECT_EQ(j["tasks"][0]["id"], table.tasks[0].id);

  // Rewriting replaces the file whole.
  write_manifest(file, spec, TaskTable{});
  EXPECT_TRUE(read_manifest(file).table.tasks.empty());
}

TEST_F(ManifestTest, EntriesMayBeDeletedReorderedOrSplit) {
  json j = json::parse(manifest_text(spec, table));
  json first = j, second = j;
  first["tasks"] = json::array();
  second["tasks"] = json::array();
  for (std::size_t i = 0; i < j["tasks"].size(); ++i)
    (i % 2 ? first : second)["tasks"].push_back(j["tasks"][i]);
  std::reverse(first["tasks"].begin(), first["tasks"].end());
  const Manifest a = parse_manifest(first.dump());
  const Manifest b = parse_manifest(second.dump());
  EXPECT_EQ(a.table.tasks.size() + b.table.tasks.size(), table.tasks.size());
  EXPECT_EQ(a.table.tasks.front().id, table.tasks[5].id);  // file order is kept
  EXPECT_EQ(b.table.tasks.front().index, 0);
  // An edited cost estimate is harmless: it is recomputed.
  j["tasks"][0]["est_rod_steps"] = 1;
  EXPECT_EQ(parse_manifest(j.dump()).table.tasks[0].est_rod_steps, table.tasks[0].est_rod_steps);
}

TEST_F(ManifestTest, EditedEntriesAreRefused) {
  const json good = json::parse(manifest_text(spec, table));
  json j = good;
  j["tasks"][1]["R"] = 8;
  EXPECT_NE(refused(j, "/tasks/1/id").find("does not match"), std::string::npos);
  j = good, j["tasks"][2]["n"] = 16;
  refused(j, "/tasks/2/id");
  j = good, j["tasks"][0]["seed"] = 3;
  refused(j, "/tasks/0/id");
  j = good, j["tasks"][0]["id"] = "0123456789abcdef";
  refused(j, "/tasks/0/id");
  j = good, j["tasks"][0]["index"] = 3;
  refused(j, "/tasks/0/index");
  j = good, j["tasks"][0]["Lstar"] = 0.5;
  refused(j, "/tasks/0/Lstar");
  j = good, j["tasks"][0]["bed"] = "ffffffffffffffff";
  refused(j, "/tasks/0/bed");
  j = good, j["tasks"][0]["A"] = "3.01";
  refused(j, "/tasks/0/A");
  j = good, j["tasks"][0]["comment"] = "mine";
  refused(j, "/tasks/0/comment");
  j = good, j["tasks"][0].erase("seed");
  refused(j, "/tasks/0/seed");
  j = good, j["tasks"].push_back(good["tasks"][2]);
  EXPECT_NE(refused(j, "/tasks/6").find("listed twice"), std::string::npos);
  // An edited sweep section no longer produces the listed ids.
  j = good, j["sweep"]["run"]["n_rods"] = 65;
  refused(j, "/tasks/0/id");
  j = good, j["sweep"]["run"]["n_rods"] = "many";
  refused(j, "/sweep/run/n_rods");
  j = good, j["rodperc_manifest"] = 2;
  refused(j, "/rodperc_manifest");
  j = good, j.erase("sweep");
  refused(j, "/sweep");
}

TEST_F(ManifestTest, UnwritablePlaceIsAnInputError) {
  EXPECT_THROW(write_manifest((dir / "no_such_dir" / "m.json").string(), spec, table), InputError);
  EXPECT_THROW(read_manifest((dir / "absent.json").string()), InputError);
  std::ofstream(dir / "broken.json") << "{\"rodperc_manifest\": 1, ";
  try {
    read_manifest((dir / "broken.json").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
}

// The manifest reader parses with the sweep reader's limit: nesting deeper than 64 levels is
// refused while parsing, naming the file and the path, before anything recurses.
TEST_F(ManifestTest, NestingDeeperThan64LevelsIsRefusedWithItsPath) {
  const std::string file = (dir / "deep.json").string();
  auto with_description = [&](int arrays) {  // the manifest object and "sweep" are 2 levels
    json j = json::parse(manifest_text(spec, table));
    j["sweep"]["description"] = "@";
    std::string text = j.dump();
    const auto at = text.find("\"@\"");
    text.replace(at, 3,
                 std::string(static_cast<std::size_t>(arrays), '[') + "1" +
                     std::string(static_cast<std::size_t>(arrays), ']'));
    std::ofstream(file) << text;
    try {
      read_manifest(file);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string path = "/sweep/description";
  for (int i = 0; i < 62; ++i) path += "/0";
  EXPECT_EQ(
      with_description(63),
      file + ": " + path + ": nested deeper than 64 levels of lists and objects (at most 64)");
  // 64 levels parse: the sweep reader refuses the description as a value, previewed briefly.
  const std::string at64 = with_description(62);
  EXPECT_EQ(at64.rfind("/sweep/description: expected a string, got [[[[[...]]]]]", 0), 0u) << at64;
  std::ofstream(file) << std::string(100000, '[');
  try {
    read_manifest(file);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file + ": /0/0/0", 0), 0u) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 400u + file.size());
  }
}

// -0 in the sweep section is 0: a manifest written for mu = 0 reads back with -0.0 there, to
// the same tasks.
TEST_F(ManifestTest, MinusZeroInTheSweepSectionIsZero) {
  SweepSpec zero = spec;
  zero.run.confirm_window_T = 0;
  const TaskTable t0 = expand(zero);
  json j = json::parse(manifest_text(zero, t0));
  ASSERT_EQ(j["sweep"]["run"]["mu"].dump(), "0.0");
  j["sweep"]["run"]["mu"] = -0.0;
  j["sweep"]["run"]["confirm_window_T"] = -0.0;
  ASSERT_NE(j.dump().find("-0.0"), std::string::npos);
  const Manifest m = parse_manifest(j.dump(), "<minus zero>");
  ASSERT_EQ(m.table.tasks.size(), t0.tasks.size());
  for (std::size_t i = 0; i < t0.tasks.size(); ++i) EXPECT_EQ(m.table.tasks[i].id, t0.tasks[i].id);
  EXPECT_EQ(m.sweep.to_json().dump(), zero.to_json().dump());
}

// Reading looks each entry up in a hashed index of the expanded sweep, not a scan per entry.
TEST_F(ManifestTest, ManyEntriesReadInLinearTime) {
  const SweepSpec big = SweepSpec::parse(
      R"({"bed": {"n_bed": 30}, "run": {"n_rods": 1, "t_end_T": 1},
          "grid": {"R": [7], "Lstar": [0.43], "seeds": {"count": 10000}}})");
  const TaskTable t = expand(big);
  const Manifest m = parse_manifest(manifest_text(big, t));
  ASSERT_EQ(m.table.tasks.size(), 10000u);
  EXPECT_EQ(m.table.tasks[9999].id, t.tasks[9999].id);
}

}  // namespace
}  // namespace rodperc
