// Sweep files: the shipped ones parse and expand as documented; bad input is refused with the
// JSON path of the offending value first; the canonical form is stable and diffs name paths.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "sweep/json_reader.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc {
namespace {

std::string sweep_file(const std::string& name) {
  return std::string(RODPERC_SOURCE_DIR) + "/sweeps/" + name;
}

// A minimal valid sweep with `extra` spliced into the top-level object.
std::string with(const std::string& extra) {
  return R"({"grid": {"R": [7], "Lstar": [0.43]})" + (extra.empty() ? "" : ", " + extra) + "}";
}

// Parses and expands; expects an InputError whose message starts with `path` + ": ".
std::string refused(const std::string& text, const std::string& path) {
  try {
    expand(SweepSpec::parse(text));
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << "message: " << msg;
    return msg;
  }
  ADD_FAILURE() << "accepted: " << text;
  return "";
}

struct Shipped {
  const char* file;
  std::size_t tasks, beds, skipped;
  double max_rod_steps;
};

TEST(SweepSpec, ShippedSweepsParseAndExpand) {
  const Shipped expected[] = {
      {"tiny.json", 6, 2, 0, 2e8},
      {"demo.json", 51, 2, 0, 3e10},  // ~10 minutes on 2 cores (rods trap early and freeze)
      {"phase_diagram.json", 470, 5, 10, 3e12},
      {"r7_lengths.json", 55, 5, 0, 3e11},
      {"n_independence.json", 24, 3, 2, 1.5e11},
  };
  for (const auto& e : expected) {
    SCOPED_TRACE(e.file);
    const SweepSpec s = SweepSpec::from_file(sweep_file(e.file));
    const TaskTable t = expand(s);
    EXPECT_EQ(t.tasks.size(), e.tasks);
    EXPECT_EQ(t.beds().size(), e.beds);
    EXPECT_EQ(t.skipped.size(), e.skipped);
    EXPECT_LT(static_cast<double>(t.total_est_rod_steps()), e.max_rod_steps);
  }
  // And every file in sweeps/, including ones added later.
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(RODPERC_SOURCE_DIR) + "/sweeps")) {
    if (f.path().extension() != ".json") continue;
    SCOPED_TRACE(f.path().string());
    EXPECT_NO_THROW(expand(SweepSpec::from_file(f.path().string())));
  }
}

TEST(SweepSpec, PhaseDiagramCoversThePaperGrid) {
  const TaskTable t = expand(SweepSpec::from_file(sweep_file("phase_diagram.json")));
  int spheres = 0;
  for (const auto& task : t.tasks) {
    EXPECT_GE(task.input.A, 1.0);
    EXPECT_LE(task.input.A, 10.0);
    EXPECT_EQ(task.input.run.n_rods, 1000);
    spheres += task.input.n == 1;
  }
  EXPECT_EQ(spheres, 7 * 5);  // the sphere limit at every R, 5 seeds
}

TEST(SweepSpec, DefaultsAreTheStructDefaults) {
  const SweepSpec s = SweepSpec::parse(with(""));
  nlohmann::json run = s.to_json()["run"];
  EXPECT_EQ(run["rods_per_block"], 0);  // dispatch (automatic), not a RunParams member
  run.erase("rods_per_block");
  EXPECT_EQ(run, run_to_json(RunParams{}));
  EXPECT_EQ(s.to_json()["bed"], bed_to_json(BedProtocol{}));
  EXPECT_EQ(s.to_json()["material"], material_to_json(Material{}));
  EXPECT_FALSE(s.skip_invalid);
  ASSERT_EQ(s.grids.size(), 1u);
  EXPECT_EQ(s.grids[0].n, std::vector<int>{kAutoN});
  EXPECT_EQ(s.grids[0].seeds, std::vector<std::uint64_t>{1});
  EXPECT_EQ(s.to_json()["grid"]["n"], "auto");
}

// run.rods_per_block splits tasks into blocks for dispatch: it is read, range-checked and kept
// in the canonical form, but no task's inputs or id depend on it, and explicit tasks may not set
// it (it is not a run parameter of a task).
TEST(SweepSpec, RodsPerBlockIsDispatchNotATaskInput) {
  const SweepSpec a = SweepSpec::parse(with(R"("run": {"n_rods": 50})"));
  const SweepSpec b = SweepSpec::parse(with(R"("run": {"n_rods": 50, "rods_per_block": 7})"));
  EXPECT_EQ(a.rods_per_block, 0);
  EXPECT_EQ(b.rods_per_block, 7);
  EXPECT_EQ(SweepSpec::from_json(b.to_json()).rods_per_block, 7);
  const TaskTable ta = expand(a), tb = expand(b);
  ASSERT_EQ(ta.tasks.size(), tb.tasks.size());
  for (std::size_t i = 0; i < ta.tasks.size(); ++i) EXPECT_EQ(ta.tasks[i].id, tb.tasks[i].id);
  EXPECT_EQ(diff_specs(a, b), std::vector<std::string>{"/run/rods_per_block: 0 vs 7"});
  refused(with(R"("run": {"rods_per_block": -1})"), "/run/rods_per_block");
  refused(with(R"("run": {"rods_per_block": 1.5})"), "/run/rods_per_block");
  refused(R"({"tasks": [{"R": 7, "Lstar": 0.43, "run": {"rods_per_block": 3}}]})",
          "/tasks/0/run/rods_per_block");
}

TEST(SweepSpec, CanonicalFormIsIdempotent) {
  for (const char* f : {"tiny.json", "demo.json", "phase_diagram.json", "n_independence.json"}) {
    const SweepSpec a = SweepSpec::from_file(sweep_file(f));
    const SweepSpec b = SweepSpec::from_json(a.to_json());
    EXPECT_EQ(a.to_json().dump(), b.to_json().dump()) << f;
    EXPECT_TRUE(diff_specs(a, b).empty()) << f;
  }
}

TEST(SweepSpec, RangesExpandToCleanLists) {
  const SweepSpec s = SweepSpec::parse(
      R"({"grid": {"R": {"from": 5, "to": 7, "count": 5}, "Lstar": {"from": 0.1, "to": 0.5, "step": 0.1},
          "n": [5, "auto"], "seeds": {"count": 3, "first": 10}}})");
  const auto& g = s.grids.at(0);
  EXPECT_EQ(g.R, (std::vector<double>{5, 5.5, 6, 6.5, 7}));
  EXPECT_EQ(g.values,
            (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5}));  // exactly, no 0.30000000000000004
  EXPECT_EQ(g.n, (std::vector<int>{5, kAutoN}));
  EXPECT_EQ(g.seeds, (std::vector<std::uint64_t>{10, 11, 12}));
  EXPECT_EQ(s.to_json()["grid"]["Lstar"].dump(), "[0.1,0.2,0.3,0.4,0.5]");
  EXPECT_EQ(s.to_json()["grid"]["n"].dump(), "[5,\"auto\"]");
}

TEST(SweepSpec, UnknownKeysAreRefusedWithTheirPath) {
  EXPECT_NE(refused(with(R"("grd": 1)"), "/grd").find("did you mean \"grid\""), std::string::npos);
  EXPECT_NE(refused(with(R"("run": {"n_rod": 10})"), "/run/n_rod").find("n_rods"),
            std::string::npos);
  refused(with(R"("material": {"k_n": 1e5})"), "/material/k_n");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seed": [1]}})", "/grid/seed");
  refused(R"({"grid": {"R": {"from": 5, "to": 7, "stop": 1}, "Lstar": [0.43]}})", "/grid/R/stop");
  refused(R"({"tasks": [{"R": 7, "Lstar": 0.43, "seeds": 1}]})", "/tasks/0/seeds");
  refused(R"({"grid": [{"R": [7], "Lstar": [0.43]}, {"R": [7], "L": [0.5]}]})", "/grid/1/L");
  EXPECT_NE(refused(with(R"("bed": {"seed": 3})"), "/bed/seed").find("task's own seed"),
            std::string::npos);
}

TEST(SweepSpec, WrongTypesAreRefusedWithTheirPath) {
  EXPECT_NE(refused(with(R"("run": {"n_rods": "100"})"), "/run/n_rods").find("expected an integer"),
            std::string::npos);
  refused(with(R"("run": {"n_rods": 10.5})"), "/run/n_rods");
  refused(with(R"("run": {"clip_attractive": 1})"), "/run/clip_attractive");
  refused(with(R"("material": {"k_n_dyn_cm": null})"), "/material/k_n_dyn_cm");
  refused(with(R"("name": 3)"), "/name");
  refused(with(R"("skip_invalid": "yes")"), "/skip_invalid");
  refused(with(R"("run": [])"), "/run");
  refused(with(R"("tasks": {"R": 7})"), "/tasks");
  refused(R"({"grid": {"R": [7, "8"], "Lstar": [0.43]}})", "/grid/R/1");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "n": "five"}})", "/grid/n");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [1.5]}})", "/grid/seeds/0");
  refused(R"([1, 2])", "/");
  // Integral floats are integers: JSON has one number type.
  EXPECT_EQ(SweepSpec::parse(with(R"("run": {"n_rods": 1e3})")).run.n_rods, 1000);
}

TEST(SweepSpec, OutOfRangeValuesAreRefusedWithTheirPath) {
  EXPECT_EQ(refused(R"({"grid": {"R": [7, 8, 0.5], "Lstar": [0.43]}})", "/grid/R/2"),
            "/grid/R/2: R = 0.5 is invalid: R must be > 1");
  refused(R"({"grid": {"R": {"from": 0.5, "to": 7, "step": 1}, "Lstar": [0.43]}})", "/grid/R/from");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43, -0.1]}})", "/grid/Lstar/1");
  refused(R"({"grid": {"R": [7], "A": [0.5]}})", "/grid/A/0");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "n": [5, 65]}})", "/grid/n/1");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [1, -2]}})", "/grid/seeds/1");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": {"count": 0}}})", "/grid/seeds/count");
  refused(with(R"("run": {"t_end_T": -1})"), "/run/t_end_T");
  refused(with(R"("run": {"n_rods": 0})"), "/run/n_rods");
  refused(with(R"("run": {"dt_fraction": 200})"), "/run/dt_fraction");
  refused(with(R"("run": {"mu": -0.1})"), "/run/mu");
  refused(with(R"("run": {"kt_ratio": 0})"), "/run/kt_ratio");
  refused(with(R"("run": {"gammat_ratio": -1})"), "/run/gammat_ratio");
  refused(with(R"("run": {"t_end_T": 1, "sample_dt_T": 2})"), "/run/sample_dt_T");
  refused(with(R"("material": {"gamma_n_g_s": -0.1})"), "/material/gamma_n_g_s");
  refused(with(R"("material": {"gamma_n_g_s": 1e3})"), "/material");  // overdamped bed contacts
  refused(with(R"("bed": {"phi_final": 0.7})"), "/bed/phi_final");    // above phi_max
  refused(with(R"("bed": {"n_bed": 5})"), "/bed/n_bed");
  refused(with(R"("rodperc_sweep": 2)"), "/rodperc_sweep");
}

TEST(SweepSpec, StructuralMistakesAreRefusedWithTheirPath) {
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "A": [3]}})", "/grid/A");
  refused(R"({"grid": {"R": [7]}})", "/grid/Lstar");
  refused(R"({"grid": {"Lstar": [0.43]}})", "/grid/R");
  refused(R"({"grid": {"R": [], "Lstar": [0.43]}})", "/grid/R");
  refused(R"({"grid": {"R": [7, 8, 7], "Lstar": [0.43]}})", "/grid/R/2");
  refused(R"({"grid": {"R": {"from": 5, "to": 7}, "Lstar": [0.43]}})", "/grid/R");
  refused(R"({"grid": {"R": {"from": 7, "to": 5, "step": 1}, "Lstar": [0.43]}})", "/grid/R/to");
  refused(R"({"name": "nothing"})", "/grid");
  refused(R"({"tasks": [{"R": 7}]})", "/tasks/0/Lstar");
  // A duplicate key would otherwise silently keep only one of its values.
  const std::string dup = refused(with(R"("run": {"n_rods": 10, "n_rods": 20})"), "/run/n_rods");
  EXPECT_NE(dup.find("duplicate key"), std::string::npos);
  refused(R"({"grid": [{"R": [7], "Lstar": [0.43]}, {"R": [7], "R": [8], "Lstar": [0.43]}]})",
          "/grid/1/R");
}

TEST(SweepSpec, SyntaxErrorsAndFilesNameTheSource) {
  try {
    SweepSpec::parse("{\"grid\": ", "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.json: not valid JSON", 0), 0u) << e.what();
  }
  EXPECT_THROW(SweepSpec::from_file(sweep_file("no_such_sweep.json")), InputError);
  try {
    SweepSpec::parse(R"({"grid": {"R": [0.5], "Lstar": [0.43]}})", "x.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/grid/R/0: R = 0.5 is invalid: R must be > 1 (in x.json)");
  }
}

TEST(SweepSpec, DiffNamesEveryDifferingPathWithBothValues) {
  const SweepSpec a = SweepSpec::from_file(sweep_file("tiny.json"));
  EXPECT_TRUE(diff_specs(a, a).empty());
  SweepSpec b = a;
  b.run.t_end_T = 9;
  b.grids[0].values[1] = 0.9;
  b.bed.affine = false;
  const auto d = diff_specs(a, b);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], "/bed/affine: true vs false");
  EXPECT_EQ(d[1], "/grid/Lstar/1: 1.0 vs 0.9");
  EXPECT_EQ(d[2], "/run/t_end_T: 8.0 vs 9.0");
  b = a;
  b.grids[0].seeds.push_back(3);
  ASSERT_EQ(diff_specs(a, b).size(), 1u);
  EXPECT_EQ(diff_specs(a, b)[0], "/grid/seeds: [1,2] vs [1,2,3]");
}

std::string nested(int levels, const std::string& inner = "") {
  return std::string(static_cast<std::size_t>(levels), '[') + inner +
         std::string(static_cast<std::size_t>(levels), ']');
}

std::string message_of(const std::string& text, const std::string& source) {
  try {
    expand(SweepSpec::parse(text, source));
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

// Everything after the parse recurses (messages that preview a value, copies, comparisons):
// the depth is refused while parsing, with the path of the first container too deep.
TEST(SweepSpec, NestingDeeperThan64LevelsIsRefusedWhileParsing) {
  std::string deepest;  // the path of the 65th list: /0 64 times
  for (int i = 0; i < 64; ++i) deepest += "/0";
  EXPECT_EQ(
      message_of(nested(65), "deep.json"),
      "deep.json: " + deepest + ": nested deeper than 64 levels of lists and objects (at most 64)");
  // 64 levels parse; the sweep reader then refuses the value itself, previewing it briefly.
  const std::string at64 = message_of(nested(64), "deep.json");
  EXPECT_EQ(at64.rfind("/: expected an object, got [[[[", 0), 0u) << at64;
  EXPECT_LT(at64.size(), 200u);
  EXPECT_NO_THROW(json_input::parse_strict(nested(64), "x"));
  // Objects count as lists do, and the path names their keys.
  std::string obj = R"({"grid": {"R": [7], "Lstar": [0.43]}, "description": )";
  std::string path = "/description";
  for (int i = 0; i < 64; ++i) obj += R"({"k": )";
  for (int i = 0; i < 63; ++i) path += "/k";
  obj += "1" + std::string(64, '}') + "}";
  EXPECT_EQ(message_of(obj, "o.json"),
            "o.json: " + path + ": nested deeper than 64 levels of lists and objects (at most 64)");
  // The file that crashed the reader (a stack overflow): one short line.
  const std::string crash = message_of(std::string(100000, '['), "crash.json");
  EXPECT_EQ(crash.rfind("crash.json: /0/0/0", 0), 0u) << crash;
  EXPECT_NE(crash.find("at most 64"), std::string::npos);
  EXPECT_LT(crash.size(), 400u);
  EXPECT_EQ(crash.find('\n'), std::string::npos);
}

TEST(SweepSpec, PreviewsInMessagesAreBoundedInDepthAndLength) {
  using json_input::brief;
  EXPECT_EQ(brief(nlohmann::json::parse(nested(64, "1"))), "[[[[[...]]]]]");
  nlohmann::json big = nlohmann::json::array();
  for (int i = 0; i < 100000; ++i) big.push_back(i);
  EXPECT_LE(brief(big).size(), 80u);
  EXPECT_EQ(brief(big).rfind("[0,1,2,3", 0), 0u);
  // A cut through a multi-byte character is replaced, not an exception.
  EXPECT_NO_THROW(brief(nlohmann::json(std::string(79, 'a') + "\xc3\xa9"), 80));
  const std::string s = brief(nlohmann::json(std::string(100, '\xc3')), 20);
  EXPECT_LE(s.size(), 20u);
  // A key with a newline does not break the one-line message.
  const std::string m = message_of(R"({"grid": {"R": [7], "Lstar": [0.43]}, "a\nb": 1})", "k.json");
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(m.rfind("/a\\u000ab: unknown key", 0), 0u) << m;
}

// -0 passes the checks of 0 and is 0 (JSON writes -0.0, so it would otherwise change the
// canonical form and the task id); a seed of -0 is seed 0, and no message contradicts itself.
TEST(SweepSpec, MinusZeroIsZeroAndSeedMessagesAgreeWithTheirCheck) {
  const SweepSpec a = SweepSpec::parse(with(R"("run": {"mu": -0.0, "percolating_depth_d_L": -0})"));
  const SweepSpec b = SweepSpec::parse(with(R"("run": {"mu": 0, "percolating_depth_d_L": 0})"));
  EXPECT_FALSE(std::signbit(a.run.mu));
  EXPECT_EQ(a.to_json().dump(), b.to_json().dump());
  EXPECT_TRUE(diff_specs(a, b).empty());
  const SweepSpec g =
      SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [0.43], "mu": [-0.0, 0.5]}})");
  EXPECT_EQ(g.to_json()["grid"]["mu"].dump(), "[0.0,0.5]");
  const SweepSpec o =
      SweepSpec::parse(R"({"tasks": [{"R": 7, "Lstar": 0.43, "run": {"mu": -0.0}}]})");
  EXPECT_EQ(o.to_json()["tasks"][0]["run"]["mu"].dump(), "0.0");

  const SweepSpec s =
      SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [-0, 2]}})");
  EXPECT_EQ(s.grids[0].seeds, (std::vector<std::uint64_t>{0, 2}));
  EXPECT_EQ(
      SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [-0.0]}})").grids[0].seeds,
      (std::vector<std::uint64_t>{0}));
  EXPECT_EQ(refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [-3]}})", "/grid/seeds/0"),
            "/grid/seeds/0: seed = -3 is invalid: seed must be >= 0");
  EXPECT_EQ(refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [-0, 0]}})", "/grid/seeds/1"),
            "/grid/seeds/1: seed 0 appears twice");
  refused(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [-2.0]}})", "/grid/seeds/0");
  refused(R"({"tasks": [{"R": 7, "Lstar": 0.43, "seed": -1}]})", "/tasks/0/seed");
}

// A value refused must break the rule the message states: an upper limit nobody is told about
// (1e308 for "R must be > 1", "must be > 0") is not part of the checks.
TEST(SweepSpec, BoundMessagesAgreeWithTheirChecks) {
  EXPECT_EQ(SweepSpec::parse(R"({"grid": {"R": [1e308], "Lstar": [0.43]}})").grids[0].R[0], 1e308);
  EXPECT_EQ(SweepSpec::parse(with(R"("material": {"k_n_dyn_cm": 1.7e308})")).material.k_n_dyn_cm,
            1.7e308);
  EXPECT_TRUE(json_input::positive().contains(1.7e308));
  EXPECT_EQ(json_input::positive().describe(), "> 0");
  EXPECT_EQ(json_input::non_negative().describe(), ">= 0");
  EXPECT_EQ(json_input::open(1, std::numeric_limits<double>::infinity()).describe(), "> 1");
  EXPECT_EQ(refused(R"({"grid": {"R": [1], "Lstar": [0.43]}})", "/grid/R/0"),
            "/grid/R/0: R = 1 is invalid: R must be > 1");
}

// Duplicates are found with a set, not by comparing every pair (10^5 values in a list).
TEST(SweepSpec, LongListsAreCheckedForDuplicatesInLinearTime) {
  std::string seeds, Ls;
  for (int i = 0; i < 100000; ++i) {
    seeds += (i ? "," : "") + std::to_string(i + 1);
    Ls += (i ? "," : "") + std::to_string(1.0 + i * 1e-3);
  }
  const SweepSpec s = SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [)" + Ls +
                                       R"(], "seeds": [)" + seeds + "]}}");
  EXPECT_EQ(s.grids[0].seeds.size(), 100000u);
  EXPECT_EQ(s.grids[0].values.size(), 100000u);
  EXPECT_EQ(refused(R"({"grid": {"R": [7, 8, 9, 8], "Lstar": [0.43]}})", "/grid/R/3"),
            "/grid/R/3: R = 8 is invalid: it appears twice (index 1 and 3)");
}

}  // namespace
}  // namespace rodperc
