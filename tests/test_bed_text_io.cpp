// Text import/export of beds, and bed statistics on configurations with known answers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "bed/bed_check.hpp"
#include "bed/bed_stats.hpp"
#include "bed/bed_text_io.hpp"
#include "core/error.hpp"
#include "core/random.hpp"

using namespace rodperc;
namespace fs = std::filesystem;

namespace {

Bed parse(const std::string& text, const std::string& name = "t.txt", const BedCheck& check = {}) {
  std::istringstream in(text);
  return read_bed_text_stream(in, name, check);
}

// Overlaps of any size accepted: for the tests of parsing and numbers, not of beds.
BedCheck any_overlap() {
  BedCheck c;
  c.allow_overlap_d_L = 100;
  return c;
}

// The InputError message of parsing text ("" if it parsed).
std::string parse_error(const std::string& text, const BedCheck& check = {}) {
  try {
    parse(text, "bad.txt", check);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& msg, const std::string& needle) {
  return msg.find(needle) != std::string::npos;
}

// n x n x n simple cubic spheres of diameter d at spacing a (a box of n a), as text.
std::string cubic_text(int n, double a, double d) {
  std::ostringstream t;
  t.precision(17);
  t << "box " << n * a << " " << n * a << " " << n * a << "\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        t << (i + 0.5) * a << " " << (j + 0.5) * a << " " << -(k + 0.5) * a << " " << d << "\n";
  return t.str();
}

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() /
      ("rodperc_bed_text_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

Bed two_spheres(double x1, double x2, double d1 = 1.0, double d2 = 1.0) {
  Bed b;
  b.box = PeriodicBox{10, 10, 10};
  b.x = {x1, x2}, b.y = {1, 1}, b.z = {-1, -1}, b.d = {d1, d2};
  return b;
}

}  // namespace

TEST(BedTextIo, RoundTripIsBitExact) {
  // Awkward doubles: thirds, tiny and huge exponents, -0, values next to the box edge.
  Bed b;
  b.box = PeriodicBox{11.330000000000002, 1.0 / 3.0 * 34.0, 20.39412345678901};
  RandomStream rng(42, StreamKind::Bed, 99);
  for (int i = 0; i < 500; ++i) {
    b.x.push_back(rng.uniform() * b.box.Lx_d_L);
    b.y.push_back(rng.uniform() * b.box.Ly_d_L);
    b.z.push_back(-rng.uniform() * b.box.Lz_d_L - 1e-300);
    b.d.push_back(0.5 + rng.uniform());
  }
  b.x.push_back(-0.0), b.y.push_back(std::nextafter(b.box.Ly_d_L, 0.0)),
      b.z.push_back(-b.box.Lz_d_L);
  b.d.push_back(std::nextafter(kMinDiameter_d_L, 1.0));  // the smallest diameter a bed may have
  b.id = "abc";
  b.origin = "protocol";
  const fs::path dir = temp_dir();
  const std::string path = (dir / "bed.txt").string();
  write_bed_text(b, path);
  const Bed r = read_bed_text(path, any_overlap());  // random centres: spheres overlap
  ASSERT_EQ(r.size(), b.size());
  EXPECT_EQ(r.box.Lx_d_L, b.box.Lx_d_L);
  EXPECT_EQ(r.box.Ly_d_L, b.box.Ly_d_L);
  EXPECT_EQ(r.box.Lz_d_L, b.box.Lz_d_L);
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_EQ(std::signbit(r.x[i]), std::signbit(b.x[i])) << i;
    ASSERT_EQ(r.x[i], b.x[i]) << i;
    ASSERT_EQ(r.y[i], b.y[i]) << i;
    ASSERT_EQ(r.z[i], b.z[i]) << i;
    ASSERT_EQ(r.d[i], b.d[i]) << i;
  }
  EXPECT_EQ(r.origin, "import:" + path);
  EXPECT_EQ(r.id, bed_content_id(r));
  // Writing the imported bed again gives the same content, hence the same id.
  write_bed_text(r, path);
  EXPECT_EQ(read_bed_text(path, any_overlap()).id, r.id);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "bed.txt");  // no temp left
  fs::remove_all(dir);
}

TEST(BedTextIo, SeparatorsCommentsAndOptionalDiameter) {
  const Bed a = parse(
      "# made by hand\n"
      "\n"
      "box 4, 5,6   # trailing comment\n"
      "1,2,-3\n"
      "  1.5\t2.5 -3.5 0.5\n"
      "# another comment\n"
      "+2, 1e0 , -1.25e+0, 2\n");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.box.Lx_d_L, 4);
  EXPECT_EQ(a.box.Ly_d_L, 5);
  EXPECT_EQ(a.box.Lz_d_L, 6);
  EXPECT_EQ(a.x[0], 1);
  EXPECT_EQ(a.y[0], 2);
  EXPECT_EQ(a.z[0], -3);
  EXPECT_EQ(a.d[0], 1.0);
  EXPECT_EQ(a.x[1], 1.5);
  EXPECT_EQ(a.d[1], 0.5);
  EXPECT_EQ(a.x[2], 2);
  EXPECT_EQ(a.y[2], 1);
  EXPECT_EQ(a.z[2], -1.25);
  EXPECT_EQ(a.d[2], 2);
  EXPECT_EQ(a.origin, "import:t.txt");
  // Same numbers, other formatting: same id; one number changed: another id.
  const Bed b = parse("box 4 5 6\n1 2 -3 1\n1.5 2.5 -3.5 0.5\n2 1 -1.25 2\n");
  EXPECT_EQ(a.id, b.id);
  EXPECT_NE(a.id, parse("box 4 5 6\n1 2 -3 1\n1.5 2.5 -3.5 0.5\n2 1 -1.5 2\n").id);
}

TEST(BedTextIo, PositionsAreWrappedIntoTheBox) {
  const Bed a = parse("box 2 4 8\n-0.25 4 0.5\n2 -4 8\n0.5 1 -8\n", "t.txt", any_overlap());
  EXPECT_EQ(a.x[0], 1.75);
  EXPECT_EQ(a.y[0], 0);
  EXPECT_EQ(a.z[0], -7.5);
  EXPECT_EQ(a.x[1], 0);
  EXPECT_EQ(a.y[1], 0);
  EXPECT_EQ(a.z[1], -8);
  EXPECT_EQ(a.z[2], -8);  // inside [-Lz, 0): kept
  // Far from the box (where L * floor(v / L) would round past v) a sphere is refused with its
  // line, never wrapped to a meaningless place.
  const std::string m = parse_error("box 1000 1000 100\n1e308 -1e308 1.7976931348623156e308 1\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "outside")) << m;
}

TEST(BedTextIo, ErrorsNameFileLineAndProblem) {
  std::string m = parse_error("# no box\n1 2 -3\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "box")) << m;
  m = parse_error("box 4 4 4\n1 two -3\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "'two' is not a number") && has(m, "column y")) << m;
  m = parse_error("box 4 4 4\n1 2 -3 1 5\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "3 or 4 numbers")) << m;
  m = parse_error("box 4 4 4\n1 2\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "got 2")) << m;
  m = parse_error("box 4 0 4\n1 2 -3\n");
  EXPECT_TRUE(has(m, "bad.txt:1:") && has(m, "Ly") && has(m, "positive")) << m;
  m = parse_error("box 4 4\n");
  EXPECT_TRUE(has(m, "bad.txt:1:") && has(m, "box Lx Ly Lz")) << m;
  m = parse_error("box 4 4 4\n1 2 -3 -1\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "diameter")) << m;
  // A line without d in a box narrower than the default d = 1: the message names the default.
  m = parse_error("box 0.5 4 4\n0.1 2 -3\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "d = 1 (the default)") && has(m, "fit")) << m;
  m = parse_error("box 4 4 4\n\n1 2 -3 nan\n");
  EXPECT_TRUE(has(m, "bad.txt:3:") && has(m, "not finite")) << m;
  m = parse_error("box 4 4 4\nbox 4 4 4\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "second")) << m;
  m = parse_error("box 4 4 4\n# only comments\n");
  EXPECT_TRUE(has(m, "bad.txt") && has(m, "no spheres")) << m;
  m = parse_error("");
  EXPECT_TRUE(has(m, "no 'box")) << m;
  EXPECT_THROW(read_bed_text("/nonexistent/dir/bed.txt"), InputError);
}

TEST(BedCheck, OverlapsBeyondTheToleranceAreRefusedNamingBothLines) {
  // Every sphere d = 2 on a lattice of 1.05 (phi 3.6): refused, a worst pair's lines named.
  std::string m = parse_error(cubic_text(4, 1.05, 2.0));
  EXPECT_TRUE(has(m, "bad.txt:") && has(m, "the sphere of line") && has(m, "overlap by 0.95 d_L") &&
              has(m, "832 pairs") && has(m, "--allow-overlap"))
      << m;
  // ... unless the overlaps are accepted by a stated tolerance.
  BedCheck lenient;
  lenient.allow_overlap_d_L = 0.96;
  EXPECT_EQ(parse_error(cubic_text(4, 1.05, 2.0), lenient), "");
  // The default: 1e-3 of the smaller diameter. Touching spheres and overlaps below it pass.
  EXPECT_EQ(parse_error(cubic_text(4, 1.0, 1.0)), "");
  EXPECT_EQ(parse_error(cubic_text(4, 1.0 - 0.9e-3, 1.0)), "");
  m = parse_error(cubic_text(4, 1.0 - 1.1e-3, 1.0));
  EXPECT_TRUE(has(m, "0.001 of the smaller diameter") && has(m, "pairs beyond")) << m;
  // Polydisperse: the smaller diameter sets it (0.1 here: 1e-4 d_L).
  EXPECT_EQ(parse_error("box 10 10 10\n1 1 -1 1\n1.54992 1 -1 0.1\n"), "");
  m = parse_error("box 10 10 10\n1 1 -1 1\n1.5498 1 -1 0.1\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "line 3") && has(m, "0.0002 d_L")) << m;
  // Across the periodic boundary.
  m = parse_error("box 10 10 10\n# wrapped\n0.1 5 -5\n9.9 5 -5\n");
  EXPECT_TRUE(has(m, "bad.txt:3:") && has(m, "line 4") && has(m, "overlap by 0.8")) << m;
  // Coincident centres are never a bed, whatever the tolerance.
  m = parse_error("box 10 10 10\n1 1 -1\n1 1 -1\n", lenient);
  EXPECT_TRUE(has(m, "same centre")) << m;
}

TEST(BedCheck, DiametersAndCoordinatesHaveStatedBounds) {
  std::string m = parse_error("box 10 10 10\n1 1 -1 1e-300\n3 3 -3\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "1e-300") && has(m, "at least 0.001 d_L")) << m;
  EXPECT_EQ(parse_error("box 10 10 10\n1 1 -1 0.001\n3 3 -3\n"), "");
  m = parse_error("box 10 10 10\n1 1 -1\n1e300 3 -3\n");
  EXPECT_TRUE(has(m, "bad.txt:3:") && has(m, "x = 1e+300") && has(m, "[-10, 20)")) << m;
  m = parse_error("box 10 10 10\n1 -10.5 -1\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "y = -10.5")) << m;
  m = parse_error("box 10 10 10\n1 1 20\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "z = 20") && has(m, "[-20, 20)")) << m;
  m = parse_error("box 10 10 10\n1 1 inf\n");
  EXPECT_TRUE(has(m, "bad.txt:2:") && has(m, "not finite")) << m;
  // One box length beyond the box is a periodic image, wrapped; z may be in [0, Lz) too.
  const Bed b = parse("box 10 10 10\n-9.5 19.5 9.5\n");
  EXPECT_EQ(b.x[0], 0.5);
  EXPECT_EQ(b.y[0], 9.5);
  EXPECT_EQ(b.z[0], -0.5);
}

TEST(BedCheck, BedFilesAreCheckedByIndexAndProtocolBedsByTheirOwnTolerance) {
  Bed b = two_spheres(1.0, 1.7);  // overlap 0.3 d_L
  b.origin = "import:x.txt";
  try {
    check_bed(b, BedSource{"bed.h5", {}});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "bed.h5: sphere 0 (indices from 0)") && has(e.what(), "sphere 1"))
        << e.what();
  }
  // Built by the protocol: refused only past half the smaller diameter.
  b.origin = "protocol";
  EXPECT_NO_THROW(check_bed(b, BedSource{"bed.h5", {}}));
  b.x[1] = 1.4;
  EXPECT_THROW(check_bed(b, BedSource{"bed.h5", {}}), InputError);
  // Coordinates of a bed file are inside the box, as rodperc writes them.
  Bed c = two_spheres(1.0, 3.0);
  c.z[1] = 0.5;
  try {
    check_bed(c, BedSource{"bed.h5", {}});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "sphere 1") && has(e.what(), "z = 0.5") && has(e.what(), "[-10, 0)"))
        << e.what();
  }
  c.z[1] = -1, c.d[1] = std::nan("");
  EXPECT_THROW(check_bed(c, BedSource{"bed.h5", {}}), InputError);
  c.d[1] = 1, c.box.Ly_d_L = std::numeric_limits<double>::infinity();
  EXPECT_THROW(check_bed(c, BedSource{"bed.h5", {}}), InputError);
}

TEST(BedCheck, TheCellGridFindsWhatAllPairsFind) {
  // A random polydisperse bed (diameters 0.05 to 3) against the O(N^2) count of every pair.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Bed b;
    b.box = PeriodicBox{7, 8, 9};
    RandomStream rng(seed, StreamKind::Bed, 7);
    for (int i = 0; i < 400; ++i) {
      b.x.push_back(rng.uniform() * 7), b.y.push_back(rng.uniform() * 8);
      b.z.push_back(-rng.uniform() * 9);
      b.d.push_back(i % 10 == 0 ? 3.0 : 0.05 + 0.5 * rng.uniform());
    }
    BedCheck c;
    c.allow_overlap_d_L = 0.01;
    long want = 0;
    double worst = 0;
    const double L[3] = {7, 8, 9};
    for (std::size_t i = 0; i < b.size(); ++i)
      for (std::size_t j = i + 1; j < b.size(); ++j) {
        const double p[3] = {b.x[j] - b.x[i], b.y[j] - b.y[i], b.z[j] - b.z[i]};
        double r2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double dx = p[a] - L[a] * std::round(p[a] / L[a]);
          r2 += dx * dx;
        }
        const double ov = 0.5 * (b.d[i] + b.d[j]) - std::sqrt(r2);
        if (ov > 0.01) ++want, worst = std::max(worst, ov);
      }
    const OverlapFinding f = find_overlaps(b, c);
    EXPECT_EQ(f.pairs_beyond, want) << seed;
    EXPECT_DOUBLE_EQ(f.overlap_d_L, worst) << seed;
  }
}

TEST(BedCheck, AMillionSpheresAreCheckedInLinearTime) {
  // 100^3 touching unit spheres; then one moved into its neighbour.
  Bed b;
  b.box = PeriodicBox{100, 100, 100};
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      for (int k = 0; k < 100; ++k)
        b.x.push_back(i + 0.5), b.y.push_back(j + 0.5), b.z.push_back(-k - 0.5), b.d.push_back(1);
  b.origin = "import:big.txt";
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(check_bed(b, BedSource{"big.h5", {}}));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 10.0);  // about 0.3 s here: all pairs would be 5e11
  b.x[123456] += 0.01;
  const OverlapFinding f = find_overlaps(b, BedCheck{});
  EXPECT_EQ(f.pairs_beyond, 1);
  EXPECT_TRUE(f.i == 123456u || f.j == 123456u) << f.i << " " << f.j;
  EXPECT_NEAR(f.overlap_d_L, 0.01, 1e-9);
}

TEST(BedTextIo, FailedWriteLeavesNothing) {
  const Bed b = two_spheres(1, 3);
  // A bad output path is bad input (the output gate, core/output_file.hpp).
  EXPECT_THROW(write_bed_text(b, "/nonexistent/dir/bed.txt"), InputError);
  const fs::path dir = temp_dir();
  const fs::path target = dir / "sub";
  fs::create_directories(target);  // a directory in the way
  EXPECT_THROW(write_bed_text(b, target.string()), InputError);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path(), target);
  }
  EXPECT_EQ(entries, 1u);
  fs::remove_all(dir);
}

TEST(BedStats, TwoSpheresGapAndOverlapAreExact) {
  BedStats s = compute_bed_stats(two_spheres(1.0, 2.5));
  EXPECT_EQ(s.nn_distance[0], 1.5);
  EXPECT_EQ(s.nn_gap[1], 0.5);
  EXPECT_EQ(s.median_nn_gap, 0.5);
  EXPECT_EQ(s.max_overlap, 0.0);
  EXPECT_EQ(s.overlapping_pairs, 0);
  s = compute_bed_stats(two_spheres(1.0, 1.75));
  EXPECT_EQ(s.nn_gap[0], -0.25);
  EXPECT_EQ(s.max_overlap, 0.25);
  EXPECT_EQ(s.overlapping_pairs, 1);
  // Across the periodic boundary, polydisperse: contact distance (1 + 0.5)/2 = 0.75.
  s = compute_bed_stats(two_spheres(0.25, 9.5, 1.0, 0.5));
  EXPECT_EQ(s.nn_distance[0], 0.75);
  EXPECT_EQ(s.nn_gap[0], 0.0);
  EXPECT_EQ(s.max_overlap, 0.0);
  // One sphere: its nearest neighbour is its own image.
  Bed one = two_spheres(1, 1);
  one.x.pop_back(), one.y.pop_back(), one.z.pop_back(), one.d.pop_back();
  s = compute_bed_stats(one);
  EXPECT_EQ(s.nn_distance[0], 10.0);
  EXPECT_EQ(s.nn_gap[0], 9.0);
}

TEST(BedStats, SimpleCubicLattice) {
  // 6 x 6 x 6 touching unit spheres, spacing 1: phi = pi/6, every gap 0, g(r) peak at r = 1.
  Bed b;
  b.box = PeriodicBox{6, 6, 6};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        b.x.push_back(i + 0.5), b.y.push_back(j + 0.5), b.z.push_back(-k - 0.5), b.d.push_back(1);
  const BedStats s = compute_bed_stats(b, 4.0, 96);  // r_max clamped to L/2 = 3; width 1/32
  EXPECT_NEAR(s.phi, std::numbers::pi / 6.0, 1e-14);
  EXPECT_EQ(s.r_max, 3.0);
  EXPECT_EQ(s.median_nn_distance, 1.0);
  EXPECT_EQ(s.median_nn_gap, 0.0);
  EXPECT_EQ(s.max_overlap, 0.0);
  // Bin [1, 1 + 1/32) holds the 6 neighbours at r = 1 (number density 1); nothing below it.
  // (The 12 at sqrt 2 give a slightly higher g: the lattice's peak is not at contact.)
  ASSERT_EQ(s.g_r_centres[32], 1.0 + 1.0 / 64.0);
  const double r0 = 1.0, r1 = 1.0 + 1.0 / 32.0;
  EXPECT_NEAR(s.g_r[32], 6.0 / (4.0 / 3.0 * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0)),
              1e-9);
  for (int k = 0; k < 32; ++k) EXPECT_EQ(s.g_r[k], 0.0) << k;
  long total = 0;
  for (long c : s.gap_hist) total += c;
  EXPECT_EQ(total, 216);
  // Same lattice through the cell-list path (bigger box, r_max small enough for 3+ cells).
  const BedStats c = compute_bed_stats(b, 1.5, 48);
  EXPECT_EQ(c.median_nn_distance, 1.0);
  EXPECT_NEAR(c.g_r[32], s.g_r[32], 1e-9);
  EXPECT_NEAR(c.g_peak, s.g_peak, 1e-9);  // the sqrt 2 shell, within both ranges
}

TEST(BedStats, RefusesEmptyBed) { EXPECT_THROW(compute_bed_stats(Bed{}), InputError); }
