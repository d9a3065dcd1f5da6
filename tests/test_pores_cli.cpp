// rodperc pores on every bed format: an imported text bed, a bed file and a
// single-task store, with --json, --out and --write; and the refusal of overlapping beds.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"
#include "pores/pore_geometry.hpp"
#include "pores/pore_network.hpp"
#include "scratch_dir.hpp"
#include "store/bed_file.hpp"
#include "store/pores_io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rodperc;

namespace {

fs::path scratch(const std::string& name) {
  return rodperc::testing::scratch_in("pores_cli", name);
}

using Out = rodperc::testing::CliOut;
using rodperc::testing::slurp;

Out cli(const std::string& args) {
  return rodperc::testing::run_rodperc(args, scratch("stdout.txt").parent_path());
}

// FCC of touching unit spheres (3 conventional cubes a side), squeezed along z by `squeeze`
// (1: touching; < 1: neighbours in z overlap).
std::string fcc_text(const std::string& name, double squeeze = 1.0) {
  const fs::path p = scratch(name);
  std::ofstream out(p);
  const double a = std::sqrt(2.0), L = 3 * a;
  out << std::setprecision(17) << "# FCC, touching spheres\nbox " << L << " " << L << " "
      << L * squeeze << "\n";
  const double basis[4][3] = {{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (const auto& s : basis)
          out << (i + s[0]) * a + 0.1 << " " << (j + s[1]) * a + 0.1 << " "
              << -((k + s[2]) * a + 0.1) * squeeze << "\n";
  return p.string();
}

}  // namespace

TEST(PoresCli, ImportedTextBedGivesTheLatticeAnswer) {
  const std::string bed = fcc_text("fcc.txt");
  const Out r = cli("pores '" + bed + "' --json --trap-R 6.3,6.6 --walkers 200");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  const json& b = j[0];
  EXPECT_EQ(b["spheres"], 108);
  EXPECT_EQ(b["pores"], 6 * 108);
  EXPECT_EQ(b["narrow_throats"], 0);
  EXPECT_NEAR(b["R_perc"].get<double>(), pores::kR_t, 1e-6);
  EXPECT_NEAR(b["throat"]["min_d_L"].get<double>(), 2 / std::sqrt(3.0) - 1, 1e-9);
  // R = 6.3 spheres all stop near the top; R = 6.6 spheres all pass.
  EXPECT_EQ(b["trapping"]["by_R"][0]["stopped"], 200);
  EXPECT_EQ(b["trapping"]["by_R"][1]["stopped"], 0);
  // Text output names the threshold.
  const Out t = cli("pores '" + bed + "' --trap-R 6");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("R_perc = 6.464"), std::string::npos) << t.out;
}

TEST(PoresCli, OutWritesABedFileWithItsPoreGroup) {
  const std::string bed = fcc_text("fcc_out.txt");
  const std::string out = scratch("fcc_pores.h5").string();
  const Out r = cli("pores '" + bed + "' --out '" + out + "' --trap-R 6");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ids = store::bed_ids_h5(out);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_NEAR(store::read_pores_R_perc(out, ids[0]), pores::kR_t, 1e-6);
  // The bed file still reads as a bed.
  EXPECT_EQ(cli("pores '" + out + "' --trap-R 6").code, 0);
}

TEST(PoresCli, WriteAddsThePoreGroupToAStore) {
  const std::string st = scratch("one.h5").string();
  Out r = cli("run --R 6 --A 1 --n 1 --rods 4 --t-end 1 --n-bed 300 --out '" + st + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ids = store::bed_ids_h5(st);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_TRUE(std::isnan(store::read_pores_R_perc(st, ids[0])));
  r = cli("pores '" + st + "' --write --json --trap-R 6");
  ASSERT_EQ(r.code, 0) << r.err;
  const double R_perc = json::parse(r.out)[0]["R_perc"].get<double>();
  EXPECT_GT(R_perc, 1.5);
  EXPECT_LT(R_perc, pores::kR_t);  // a random bed has wider bottlenecks than a packed layer
  EXPECT_DOUBLE_EQ(store::read_pores_R_perc(st, ids[0]), R_perc);
  // The store's tasks and bed still verify and read.
  r = cli("summary '" + st + "' --json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"done\""), std::string::npos) << r.out;
  // Rewriting replaces the group.
  EXPECT_EQ(cli("pores '" + st + "' --write --trap-R 6").code, 0);
}

TEST(PoresCli, OverlappingBedIsRefusedWithOneLine) {
  // Squeezing by 5% in z: neighbours overlap by about 0.03 d_L.
  const std::string bed = fcc_text("fcc_squeezed.txt", 0.95);
  const Out r = cli("pores '" + bed + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(bed + ":"), std::string::npos) << r.err;  // and the line
  EXPECT_NE(r.err.find("--allow-overlap D"), std::string::npos) << r.err;
  // Accepted on reading but beyond the pores' own tolerance: refused too.
  const Out r2 = cli("pores '" + bed + "' --allow-overlap 0.05 --overlap-tol 0.01");
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.err.find("--overlap-tol 0.01 d_L"), std::string::npos) << r2.err;
  // A stated larger tolerance accepts it and reports the throats the overlaps close (either
  // option: --overlap-tol alone also lets the bed in).
  for (const char* opt : {"--overlap-tol 0.05", "--allow-overlap 0.05"}) {
    const Out ok = cli("pores '" + bed + "' " + opt + " --json --trap-R 6");
    ASSERT_EQ(ok.code, 0) << ok.err;
    const json j = json::parse(ok.out)[0];
    EXPECT_GT(j["narrow_throats"].get<int>(), 0);
    EXPECT_GT(j["max_overlap_d_L"].get<double>(), 0.01);
  }
}

TEST(PoresCli, DegenerateBedsAreBadInputWithOneLine) {
  // All centres in one plane, on one line, or too few: no pore network, exit 2.
  const auto write = [](const std::string& name, const std::string& text) {
    std::ofstream(scratch(name)) << text;
    return scratch(name).string();
  };
  std::string plane = "box 12 12 40\n", line = "box 12 30 40\n";
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j)
      plane += std::to_string(i * 1.2 + 0.1) + " " + std::to_string(j * 1.2 + 0.1) + " -1\n";
    line += std::to_string(i * 1.2 + 0.1) + " 1 -1\n";
  }
  const std::pair<std::string, std::string> cases[] = {
      {write("plane.txt", plane), "lie in one plane"},
      {write("line.txt", line), "lie on one line"},
      {write("two.txt", "box 10 10 10\n1 1 -1\n3 3 -3\n"), "at least 4"}};
  for (const auto& [bed, why] : cases) {
    const Out r = cli("pores '" + bed + "'");
    EXPECT_EQ(r.code, 2) << bed << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("'" + bed + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  }
}

TEST(PoresCli, BedFilesAreCheckedOnReadingAndNamedBySphereIndex) {
  // A bed file any tool could have written (rodperc's writer takes what it is given): one
  // sphere of d = 1e-300, one pair interpenetrating.
  Bed b;
  b.box = PeriodicBox{10, 10, 10};
  b.x = {1, 3, 5, 7}, b.y = {1, 3, 5, 7}, b.z = {-1, -3, -5, -7}, b.d = {1, 1e-300, 1, 1};
  b.id = "dust", b.origin = "import:dust.txt";
  const std::string dust = scratch("dust.h5").string();
  store::write_bed_h5(b, dust);
  b.d[1] = 1, b.x[3] = 5.5, b.y[3] = 5, b.z[3] = -5, b.id = "pair";
  const std::string pair = scratch("pair.h5").string();
  store::write_bed_h5(b, pair);
  const std::pair<std::string, std::string> cases[] = {
      {dust, "sphere 1 (indices from 0): diameter d = 1e-300"},
      {pair, "sphere 2 (indices from 0): this sphere and sphere 3 overlap by 0.5 d_L"}};
  for (const auto& [bed, why] : cases)
    for (const std::string& cmd :
         {"pores '" + bed + "'", "bed --export '" + bed + "' --out '" + bed + ".txt'",
          "run --R 7 --A 1 --n 1 --rods 2 --t-end 1 --quiet --bed '" + bed + "' --out '" + bed +
              ".run.h5'"}) {
      const Out r = cli(cmd);
      EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find(bed + ": " + why), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(bed + ".txt") || fs::exists(bed + ".run.h5")) << cmd;
    }
  // A stated tolerance lets the pair in.
  const Out ok = cli("bed --export '" + pair + "' --allow-overlap 0.5 --out '" + pair + ".txt'");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(PoresCli, EstimatesTimeAndMemoryAndReportsProgress) {
  const std::string bed = fcc_text("fcc_progress.txt");
  // Progress every 0 s: a line per stage report, on stderr that is not a terminal.
  const Out r = cli("pores '" + bed + "' --trap-R 6,6.5 --walkers 100");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("108 spheres, about "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" MB (estimated)"), std::string::npos) << r.err;
  const Out p = rodperc::testing::run_rodperc("pores '" + bed + "' --trap-R 6,6.5 --walkers 100",
                                              scratch("stdout.txt").parent_path(),
                                              "RODPERC_PROGRESS_INTERVAL_S=0");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.err.find("downward walks, 50%"), std::string::npos) << p.err;
  // The estimate grows linearly with the bed: a million spheres take minutes and gigabytes.
  const pores::PoresCost big = pores::estimate_pores_cost(1000000, 42000);
  EXPECT_GT(big.seconds, 60);
  EXPECT_GT(big.megabytes, 1000);
}

TEST(PoresCli, BadOptionsExitTwo) {
  const std::string bed = fcc_text("fcc_bad.txt");
  EXPECT_EQ(cli("pores '" + bed + "' --trap-R 0.5").code, 2);
  EXPECT_EQ(cli("pores '" + bed + "' --trap-R 7:6:0.1").code, 2);
  EXPECT_EQ(cli("pores '" + bed + "' --write").code, 2);  // text bed
  EXPECT_EQ(cli("pores '" + scratch("missing.txt").string() + "'").code,
            2);  // a missing input is bad input (docs/errors.md)
}
