// The rodperc binary: run + summary --json, bed build/import/export, exit codes and messages.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "bed/bed_protocol.hpp"
#include "cli_runner.hpp"
#include "core/units.hpp"
#include "store/bed_file.hpp"
#include "store/store.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path dir() {
  static const fs::path d = [] {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    fs::path p = fs::temp_directory_path() / ("rodperc_test_cli_" + std::to_string(getpid()));
    fs::create_directories(p);
    return p;
  }();
  static const struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup;
  return d;
}

using Out = rodperc::testing::CliOut;
using rodperc::testing::slurp;

Out cli(const std::string& args) { return rodperc::testing::run_rodperc(args, dir()); }

std::string p(const std::string& name) { return "'" + (dir() / name).string() + "'"; }

// A small bed file shared by the tests (built once: about a second).
const std::string& bed_file() {
  static const std::string path = [] {
    const Out r = cli("bed --seed 1 --n-bed 300 --out " + p("bed300.h5"));
    EXPECT_EQ(r.code, 0) << r.err;
    return (dir() / "bed300.h5").string();
  }();
  return path;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Nothing at `out`, and no temporary file beside it.
void expect_no_output(const std::string& name) {
  EXPECT_FALSE(fs::exists(dir() / name)) << name;
  for (const auto& e : fs::directory_iterator(dir()))
    EXPECT_EQ(e.path().filename().string().find(name + ".tmp-"), std::string::npos) << e.path();
}

}  // namespace

TEST(CliRun, RunThenSummaryJson) {
  const Out r = cli("run --R 7 --Lstar 0.43 --n 5 --seed 1 --rods 12 --t-end 10 --bed '" +
                    bed_file() + "' --out " + p("one.h5"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  const Out s = cli("summary " + p("one.h5") + " --json");
  ASSERT_EQ(s.code, 0) << s.err;
  const json j = json::parse(s.out);
  ASSERT_TRUE(j.contains("tasks"));
  ASSERT_EQ(j["tasks"].size(), 1u);
  const json& t = j["tasks"][0];
  for (const char* k :
       {"R", "Lstar", "A", "n", "seed", "rods", "delta", "e", "dt", "steps", "trapped", "Z_trapped",
        "trap_depth_mean", "vp", "vp_err", "vp_reason", "wall_s", "status", "id"})
    EXPECT_TRUE(t.contains(k)) << k;
  // Every number of a task entry has its unit in task_units.
  ASSERT_TRUE(j.contains("task_units"));
  for (const auto& [k, v] : t.items())
    if (v.is_number() || v.is_object() || (v.is_null() && k != "vp_reason"))
      EXPECT_TRUE(j["task_units"].contains(k)) << k << " has no unit in task_units";
  EXPECT_EQ(j["task_units"]["vp"], "V");
  EXPECT_EQ(j["task_units"]["trap_depth_mean"], "d_L");
  EXPECT_EQ(t["R"].get<double>(), 7.0);
  EXPECT_EQ(t["Lstar"].get<double>(), 0.43);
  EXPECT_EQ(t["A"].get<double>(), 3.01);
  EXPECT_EQ(t["n"].get<int>(), 5);
  EXPECT_EQ(t["seed"].get<int>(), 1);
  EXPECT_EQ(t["rods"].get<int>(), 12);
  EXPECT_NEAR(t["delta"].get<double>(), (1.0 / 7.0) * (5 - 3.01) / 4, 1e-12);
  EXPECT_NEAR(t["e"].get<double>(), 0.504, 0.001);
  const double dt = t["dt"].get<double>();
  EXPECT_NEAR(dt, 7.10e-7 / rodperc::Material{}.T_s(), 0.01e-7 / rodperc::Material{}.T_s());
  EXPECT_NEAR(t["steps"].get<double>(), std::ceil(10 / dt), 1);
  EXPECT_GE(t["trapped"].get<int>(), 0);
  EXPECT_LE(t["trapped"].get<int>(), 12);
  EXPECT_TRUE(t["Z_trapped"].is_object());
  int zsum = 0;
  for (const auto& [z, c] : t["Z_trapped"].items()) zsum += c.get<int>();
  EXPECT_EQ(zsum, t["trapped"].get<int>());
  EXPECT_TRUE(t["trap_depth_mean"].is_null() == (t["trapped"].get<int>() == 0));
  // Rods of L* = 0.43 at R = 7 percolate: a velocity of the order of the paper's 0.28 V.
  ASSERT_TRUE(t["vp"].is_number()) << t["vp_reason"];
  EXPECT_GT(t["vp"].get<double>(), 0.02);
  EXPECT_LT(t["vp"].get<double>(), 1.0);
  EXPECT_GE(t["vp_err"].get<double>(), 0);
  EXPECT_GE(t["wall_s"].get<double>(), 0);
  EXPECT_EQ(t["status"], "done");
  EXPECT_TRUE(std::regex_match(t["id"].get<std::string>(), std::regex("[0-9a-f]{16}")));
  EXPECT_EQ(j["counts"]["done"].get<int>(), 1);
  // The readable table.
  const Out tab = cli("summary " + p("one.h5"));
  ASSERT_EQ(tab.code, 0) << tab.err;
  EXPECT_NE(tab.out.find(t["id"].get<std::string>()), std::string::npos);
}

TEST(CliRun, WithoutBedTheSeedsBedIsBuiltAndStored) {
  const Out r = cli("run --R 7 --A 1 --n 1 --seed 3 --rods 4 --t-end 3 --n-bed 300 --quiet --out " +
                    p("sphere.h5"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());  // --quiet
  rodperc::BedProtocol proto;
  proto.seed = 3;
  proto.n_bed = 300;
  const rodperc::Bed bed = rodperc::store::read_bed_h5((dir() / "sphere.h5").string());
  EXPECT_EQ(bed.id, rodperc::bed_protocol_id(proto, rodperc::Material{}));
  EXPECT_EQ(bed.size(), 300u);
  rodperc::store::StoreReader rd((dir() / "sphere.h5").string());
  EXPECT_EQ(rd.info().kind, "task");
  EXPECT_EQ(rd.info().tasks[0].bed_id, bed.id);
  EXPECT_EQ(rd.verify_task(0).state, rodperc::store::TaskState::Done);
}

TEST(CliRun, FrictionParametersReachTheStore) {
  // rodperc run --mu (docs/physics.md 3.1): the friction inputs and I_par are task columns, and
  // read back as the task's inputs; the default is frictionless.
  const std::string common =
      "run --R 7 --Lstar 0.43 --n 5 --seed 1 --rods 3 --t-end 2 --quiet --bed '" + bed_file() +
      "' --out ";
  ASSERT_EQ(cli(common + p("fric.h5") + " --mu 0.4 --kt-ratio 0.3 --gammat-ratio 0.2").code, 0);
  ASSERT_EQ(cli(common + p("nofric.h5")).code, 0);
  rodperc::store::StoreReader f((dir() / "fric.h5").string());
  const rodperc::TaskResult r = f.read_task(0);
  EXPECT_EQ(r.input.run.mu, 0.4);
  EXPECT_EQ(r.input.run.kt_ratio, 0.3);
  EXPECT_EQ(r.input.run.gammat_ratio, 0.2);
  EXPECT_GT(r.geometry.I_par_m_L_d_L2, 0);
  EXPECT_EQ(r.status, "done");
  rodperc::store::StoreReader n((dir() / "nofric.h5").string());
  const rodperc::TaskResult q = n.read_task(0);
  EXPECT_EQ(q.input.run.mu, 0.0);
  EXPECT_EQ(q.input.run.kt_ratio, 2.0 / 7.0);
  EXPECT_EQ(q.input.run.gammat_ratio, 0.5);
  EXPECT_NE(f.info().tasks[0].id, n.info().tasks[0].id);
}

TEST(CliRun, ContactHertzRunsTheHertzLaw) {
  // rodperc run --contact hertz (docs/physics.md 3.2): the task runs the Hertz step (its own dt
  // and contact timing, other rods), records the law, and is another task; a typo is refused.
  const std::string common =
      "run --R 7 --Lstar 0.43 --n 5 --seed 1 --rods 6 --t-end 3 --quiet --bed '" + bed_file() +
      "' --out ";
  ASSERT_EQ(cli(common + p("hertz.h5") + " --contact hertz").code, 0);
  ASSERT_EQ(cli(common + p("hooke.h5") + " --contact hooke").code, 0);
  const rodperc::testing::CliOut bad = cli(common + p("typo.h5") + " --contact herz");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--contact"), std::string::npos) << bad.err;
  rodperc::store::StoreReader h((dir() / "hertz.h5").string());
  rodperc::store::StoreReader k((dir() / "hooke.h5").string());
  const rodperc::TaskResult a = h.read_task(0), b = k.read_task(0);
  EXPECT_EQ(a.input.run.contact, rodperc::ContactModel::Hertz);
  EXPECT_EQ(b.input.run.contact, rodperc::ContactModel::Hooke);
  const rodperc::RodGeometry g = rodperc::RodGeometry::from_A(
      7, a.input.A, 5, rodperc::Material{}, 0.02, {}, rodperc::ContactModel::Hertz);
  EXPECT_EQ(a.geometry.dt_T, g.dt_T);
  EXPECT_EQ(a.geometry.contact.t_c_s, g.contact.t_c_s);
  EXPECT_LT(a.geometry.dt_T, b.geometry.dt_T);
  EXPECT_NE(a.traj_z_d_L, b.traj_z_d_L);
  EXPECT_NE(h.info().tasks[0].id, k.info().tasks[0].id);
}

TEST(CliRun, DemPathIsRecordedAndGivesTheSameResults) {
  // --dem-path: the SIMD path (default) and the scalar reference give bitwise the
  // same store data; /tasks/dem_lanes says which ran; the task id does not depend on it.
  const std::string common =
      "run --R 7 --Lstar 0.43 --n 5 --seed 1 --rods 11 --t-end 3 --quiet --bed '" + bed_file() +
      "' --out ";
  ASSERT_EQ(cli(common + p("simd.h5")).code, 0);
  ASSERT_EQ(cli(common + p("scalar.h5") + " --dem-path scalar").code, 0);
  rodperc::store::StoreReader a((dir() / "simd.h5").string());
  rodperc::store::StoreReader b((dir() / "scalar.h5").string());
  const rodperc::TaskResult v = a.read_task(0), s = b.read_task(0);
  EXPECT_GT(v.dem_lanes, 0);
  EXPECT_EQ(s.dem_lanes, 0);
  ASSERT_EQ(v.rods.size(), s.rods.size());
  for (std::size_t i = 0; i < v.rods.size(); ++i)
    EXPECT_EQ(std::memcmp(&v.rods[i], &s.rods[i], sizeof(rodperc::RodResult)), 0) << i;
  EXPECT_EQ(v.traj_z_d_L, s.traj_z_d_L);
  EXPECT_EQ(v.traj_vz_V, s.traj_vz_V);
  EXPECT_EQ(v.contact_points, s.contact_points);
  EXPECT_EQ(a.info().tasks[0].id, b.info().tasks[0].id);
  const Out bad = cli(common + p("bad.h5") + " --dem-path vector");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--dem-path"), std::string::npos) << bad.err;
}

TEST(CliRun, BadInputExitsTwoWithOneLineAndNoFile) {
  const std::string ok =
      "--seed 1 --rods 2 --t-end 1 --bed '" + bed_file() + "' --out " + p("bad.h5");
  const struct {
    std::string args, needle;
  } cases[] = {
      {"run --R 7 --Lstar 0.43 --frobnicate 1 " + ok, "unknown option --frobnicate"},
      {"run --Rr 7 --Lstar 0.43 " + ok, "did you mean --R"},
      {"run --R 7 --Lstar 0.43 " + ok + " --t-end", "--t-end given twice"},
      {"run --Lstar 0.43 " + ok + " --R", "--R needs a value"},
      {"run --R abc --Lstar 0.43 " + ok, "'abc' is not a number"},
      {"run --R 0.5 --Lstar 0.43 " + ok, "R"},
      {"run --R 7 --A 6 --n 5 " + ok, "A"},
      {"run --R 7 --A 3 --Lstar 0.43 " + ok, "not both"},
      {"run --R 7 " + ok, "--Lstar or --A"},
      {"run --R 7 --Lstar 0.43 --n 99 " + ok, "--n"},
      {"run --R 7 --Lstar 0.43 --n many " + ok, "not an integer"},
      {"run --R 7 --Lstar 0.43 --rods 0 --bed '" + bed_file() + "' --out " + p("bad.h5"), "rods"},
      {"run --R 7 --Lstar 0.43 --t-end -1 --bed '" + bed_file() + "' --out " + p("bad.h5"),
       "t_end"},
      {"run --R 7 --Lstar 0.43 --t-end nan --bed '" + bed_file() + "' --out " + p("bad.h5"),
       "finite"},
      {"run --R 7 --Lstar 0.43 --rods 2", "missing --out"},
      {"run --R 7 --Lstar 0.43 --mu -0.1 " + ok, "--mu"},
      {"run --R 7 --Lstar 0.43 --drop-gap 0.3 " + ok, "0.5 <= drop_gap"},
      {"run --R 7 --Lstar 0.43 --mu 0.5 --kt-ratio 0 " + ok, "--kt-ratio"},
      {"run --R 7 --Lstar 0.43 --mu 0.5 --gammat-ratio -1 " + ok, "--gammat-ratio"},
      {"run --R 7 --Lstar 0.43 --n-bed 300 " + ok, "cannot be used together"},
      {"run --R 7 --Lstar 0.43 --rods 2 --t-end 1 --bed '" + bed_file() + "' --out " +
           p("no/such/dir/bad.h5"),
       "does not exist or is not readable"},
      {"bed --seed 1 --import x --out " + p("bad.h5"), "exactly one"},
      {"bed --seed 1 --n-bed 0 --out " + p("bad.h5"), "--n-bed"},
      {"summary", "missing FILE"},
      {"frobnicate", "unknown command"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const Out r = cli(c.args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("rodperc: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    expect_no_output("bad.h5");
  }
}

TEST(CliRun, MissingBedExitsTwoUnreadableBedExitsOne) {
  // A missing --bed is bad input (exit 2); a damaged one a runtime failure (exit 1).
  const Out r = cli("run --R 7 --Lstar 0.43 --rods 2 --t-end 1 --bed " + p("missing_bed.h5") +
                    " --out " + p("nobed.h5"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("rodperc: ", 0), 0u);
  EXPECT_NE(r.err.find("missing_bed.h5"), std::string::npos) << r.err;
  expect_no_output("nobed.h5");
  const Out t = cli("run --R 7 --Lstar 0.43 --rods 2 --t-end 1 --bed " + p("missing_bed.txt") +
                    " --out " + p("nobed.h5"));
  EXPECT_EQ(t.code, 2) << t.err;
  expect_no_output("nobed.h5");
  // A corrupted HDF5 file (the signature, then garbage).
  {
    std::ofstream f(dir() / "garbage.h5", std::ios::binary);
    f << "\x89HDF\r\n\x1a\n" << std::string(2000, 'x');
  }
  const Out g = cli("run --R 7 --Lstar 0.43 --rods 2 --t-end 1 --bed " + p("garbage.h5") +
                    " --out " + p("nobed.h5"));
  EXPECT_EQ(g.code, 1) << g.err;
  EXPECT_EQ(lines(g.err), 1) << g.err;
  EXPECT_NE(g.err.find("garbage.h5"), std::string::npos) << g.err;
  expect_no_output("nobed.h5");
}

TEST(CliRun, NumericalFailureIsRecordedAndExitsFour) {
  const Out r = cli("run --R 7 --Lstar 0.43 --rods 3 --t-end 8 --dt-fraction 3 --bed '" +
                    bed_file() + "' --out " + p("failed.h5"));
  EXPECT_EQ(r.code, 4) << r.err;  // docs/errors.md: the task failed numerically
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("rodperc: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("failed"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir() / "failed.h5"));
  const Out s = cli("summary " + p("failed.h5") + " --json");
  ASSERT_EQ(s.code, 0) << s.err;
  const json t = json::parse(s.out)["tasks"][0];
  EXPECT_EQ(t["status"], "failed");
  EXPECT_FALSE(t["failure_reason"].get<std::string>().empty());
}

// One executor (campaign::execute_task): a task that fails numerically leaves the same stored
// state through `run` as through a one-task sweep: failed with its reason, no data, the same
// checksum.
TEST(CliRun, FailedTaskIsStoredAsByASweep) {
  const Out r =
      cli("run --R 7 --Lstar 0.43 --seed 1 --rods 3 --t-end 8 --dt-fraction 3 --n-bed 300 "
          "--trace-rods 0 "
          "--quiet --out " +
          p("fail_run.h5"));
  ASSERT_EQ(r.code, 4) << r.err;
  {
    std::ofstream f(dir() / "fail_sweep.json");
    f << R"({"rodperc_sweep": 1, "name": "one-fails", "bed": {"n_bed": 300},
             "run": {"n_rods": 3, "t_end_T": 8, "dt_fraction": 3},
             "tasks": [{"R": 7, "Lstar": 0.43, "seed": 1}]})";
  }
  const Out s =
      cli("sweep " + p("fail_sweep.json") + " --store " + p("fail_sweep.h5") + " --quiet");
  ASSERT_EQ(s.code, 4) << s.err;
  rodperc::store::StoreReader a((dir() / "fail_run.h5").string()),
      b((dir() / "fail_sweep.h5").string());
  ASSERT_EQ(a.info().tasks.size(), 1u);
  ASSERT_EQ(b.info().tasks.size(), 1u);
  EXPECT_EQ(a.info().kind, "task");
  EXPECT_EQ(b.info().kind, "campaign");
  EXPECT_EQ(a.info().tasks[0].id, b.info().tasks[0].id);
  EXPECT_EQ(a.info().tasks[0].bed_id, b.info().tasks[0].bed_id);
  const rodperc::store::TaskStatus sa = a.verify_task(0), sb = b.verify_task(0);
  EXPECT_EQ(sa.state, rodperc::store::TaskState::Failed);
  EXPECT_EQ(sb.state, rodperc::store::TaskState::Failed);
  EXPECT_FALSE(sa.detail.empty());
  EXPECT_EQ(sa.detail, sb.detail);
  EXPECT_EQ(sa.checksum, sb.checksum);
  EXPECT_EQ(sa.attempts, 1);
  EXPECT_EQ(sb.attempts, 1);
  const rodperc::TaskResult ra = a.read_task(0), rb = b.read_task(0);
  EXPECT_TRUE(ra.rods.empty());  // no data: a failed task keeps its reason only
  EXPECT_TRUE(rb.rods.empty());
  EXPECT_EQ(ra.failure_reason, rb.failure_reason);
}

TEST(CliHelp, EverySubcommandHasHelp) {
  for (const std::string c : {"", "run ", "bed ", "summary "}) {
    SCOPED_TRACE(c);
    const Out r = cli(c + "--help");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("usage:"), std::string::npos);
    EXPECT_TRUE(r.err.empty());
  }
  const Out r = cli("help run");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--Lstar"), std::string::npos);
  EXPECT_EQ(cli("").code, 2);  // no command: usage on stderr
  EXPECT_EQ(cli("--version").code, 0);
}

TEST(CliBed, TextImportThenExportGivesTheInputNumbers) {
  {
    std::ofstream f(dir() / "in.txt");
    f << "# a polydisperse test bed\n\nbox 4, 4, 5.5\n"
      << "0.5, 0.5, -0.5, 1.0\n"
      << "1.5 1.5 -1.5 0.9\n"
      << "2.5\t2.5  -2.5\n"
      << "3.25 0.125 -4.75 1.1   # trailing comment\n"
      << "0.1 3.0 -5.4 0.95\n";
  }
  Out r = cli("bed --import " + p("in.txt") + " --out " + p("imp.h5"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = cli("bed --export " + p("imp.h5") + " --format text --out " + p("out.txt"));
  ASSERT_EQ(r.code, 0) << r.err;
  // Numbers of the export, line by line.
  std::vector<std::vector<double>> rows;
  std::istringstream in(slurp(dir() / "out.txt"));
  std::string line;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    std::vector<double> v;
    if (first != "box") v.push_back(std::stod(first));
    double x;
    while (ls >> x) v.push_back(x);
    rows.push_back(v);
  }
  const std::vector<std::vector<double>> want = {
      {4, 4, 5.5},           {0.5, 0.5, -0.5, 1.0},     {1.5, 1.5, -1.5, 0.9},
      {2.5, 2.5, -2.5, 1.0}, {3.25, 0.125, -4.75, 1.1}, {0.1, 3.0, -5.4, 0.95}};
  ASSERT_EQ(rows.size(), want.size()) << slurp(dir() / "out.txt");
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_GE(rows[i].size(), 3u);
    for (std::size_t k = 0; k < want[i].size() && k < rows[i].size(); ++k)
      EXPECT_EQ(rows[i][k], want[i][k]) << i << "," << k;
    if (i > 0 && rows[i].size() == 3) EXPECT_EQ(want[i][3], 1.0);
  }
  // h5 export, and the bed imported from it, are the same bed; text beds run too.
  r = cli("bed --export " + p("imp.h5") + " --format h5 --out " + p("exp.h5"));
  ASSERT_EQ(r.code, 0) << r.err;
  const rodperc::Bed a = rodperc::store::read_bed_h5((dir() / "imp.h5").string());
  const rodperc::Bed b = rodperc::store::read_bed_h5((dir() / "exp.h5").string());
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.d, b.d);
  r = cli("run --R 7 --Lstar 0.43 --rods 2 --t-end 2 --quiet --bed " + p("in.txt") + " --out " +
          p("textbed.h5"));
  EXPECT_EQ(r.code, 0) << r.err;
  // Malformed text is bad input.
  {
    std::ofstream f(dir() / "bad.txt");
    f << "box 4 4\n1 2 3\n";
  }
  r = cli("bed --import " + p("bad.txt") + " --out " + p("bad.h5"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  expect_no_output("bad.h5");
}

TEST(CliSummary, RefusesWhatIsNotAStore) {
  {
    std::ofstream f(dir() / "notes.txt");
    f << "hello\n";
  }
  Out r = cli("summary " + p("notes.txt"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1);
  r = cli("summary " + p("nothing_here.h5"));
  EXPECT_EQ(r.code, 2) << r.err;  // a missing store is bad input
  EXPECT_EQ(lines(r.err), 1);
  r = cli("summary '" + bed_file() + "'");  // a bed file is not a store
  EXPECT_EQ(r.code, 2) << r.err;
}
