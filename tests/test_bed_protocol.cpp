// The bed protocol of docs/physics.md section 5: the paper's default bed, determinism, structure
// after the final relaxation, options, and refusal of invalid protocols.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "core/error.hpp"

using namespace rodperc;

namespace {

// The default 3000-sphere bed is built once for all tests that need it (a few seconds).
struct DefaultBed {
  Bed bed;
  BedBuildLog log;
  BedStats stats;
  double wall_s = 0;
  DefaultBed() {
    const auto t0 = std::chrono::steady_clock::now();
    bed = build_bed(BedProtocol{}, Material{}, &log);
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats = compute_bed_stats(bed);
  }
};
const DefaultBed& default_bed() {
  static const DefaultBed b;
  return b;
}

BedProtocol small(std::uint64_t seed = 7) {
  BedProtocol p;
  p.seed = seed;
  p.n_bed = 300;
  return p;
}

bool identical(const Bed& a, const Bed& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.x[i] != b.x[i] || a.y[i] != b.y[i] || a.z[i] != b.z[i] || a.d[i] != b.d[i]) return false;
  return a.box.Lx_d_L == b.box.Lx_d_L && a.box.Ly_d_L == b.box.Ly_d_L &&
         a.box.Lz_d_L == b.box.Lz_d_L;
}

void expect_refused(const BedProtocol& p, const std::string& needle) {
  try {
    build_bed(p, Material{});
    ADD_FAILURE() << "protocol with bad " << needle << " was accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    // The form of every parameter check: "bed.<name> = <value> is invalid: need <condition>".
    EXPECT_NE(msg.find("bed." + needle + " = "), std::string::npos) << msg;
    EXPECT_NE(msg.find(" is invalid: need "), std::string::npos) << msg;
  }
}

}  // namespace

TEST(BedProtocol, DefaultBedReachesPaperBoxAndPhi) {
  const auto& d = default_bed();
  RecordProperty("build_wall_s", std::to_string(d.wall_s));
  std::printf("default bed: box %.4f x %.4f x %.4f, phi %.6f, %ld steps, %.2f s\n",
              d.bed.box.Lx_d_L, d.bed.box.Ly_d_L, d.bed.box.Lz_d_L, d.bed.packing_fraction(),
              d.log.total_steps(), d.wall_s);
  ASSERT_EQ(d.bed.size(), 3000u);
  EXPECT_NEAR(d.bed.packing_fraction(), 0.600, 1e-4);
  EXPECT_NEAR(d.bed.box.Lx_d_L, 11.33, 0.01);
  EXPECT_NEAR(d.bed.box.Ly_d_L, 11.33, 0.01);
  EXPECT_NEAR(d.bed.box.Lz_d_L, 20.39, 0.01);
  EXPECT_EQ(d.bed.origin, "protocol");
  EXPECT_EQ(d.bed.id.size(), 16u);
  for (std::size_t i = 0; i < d.bed.size(); ++i) {
    ASSERT_EQ(d.bed.d[i], 1.0);
    ASSERT_TRUE(d.bed.x[i] >= 0 && d.bed.x[i] < d.bed.box.Lx_d_L) << i;
    ASSERT_TRUE(d.bed.y[i] >= 0 && d.bed.y[i] < d.bed.box.Ly_d_L) << i;
    ASSERT_TRUE(d.bed.z[i] >= -d.bed.box.Lz_d_L && d.bed.z[i] < 0) << i;
  }
}

TEST(BedProtocol, StagesAreLogged) {
  const auto& lg = default_bed().log;
  ASSERT_EQ(lg.stages.size(), 4u);
  EXPECT_EQ(lg.stages[0].name, "compress");
  EXPECT_NEAR(lg.stages[0].phi, 0.65, 1e-12);  // the last scaling step lands exactly
  // ln(0.65/0.1) / (3 ln(1/0.999)) = 624 steps; ln(0.65/0.6) / (3 ln 1.0002) = 134.
  EXPECT_NEAR(lg.stages[0].steps, 624, 1);
  EXPECT_NEAR(lg.stages[2].steps, 134, 1);
  EXPECT_NEAR(lg.stages[2].phi, 0.60, 1e-12);
  EXPECT_TRUE(lg.stages[1].converged);
  EXPECT_TRUE(lg.stages[3].converged);
  EXPECT_LT(lg.stages[1].e_kin, 1e-4 * lg.stages[1].e_pot);  // paper: E_kin/E_pot < 1e-4
  EXPECT_NEAR(lg.dt_s, 9.09e-6, 0.01e-6);
  EXPECT_NEAR(lg.gamma_b_reduced, 0.1 * Material{}.gamma_n_reduced(), 1e-12);
}

TEST(BedProtocol, RelaxedBedHasNearContactsAndNoOverlaps) {
  const auto& s = default_bed().stats;
  std::printf(
      "default bed: g(r) peak at %.3f (g = %.2f), median NN %.5f, median gap %.5f, max overlap "
      "%.3g\n",
      s.g_peak_r, s.g_peak, s.median_nn_distance, s.median_nn_gap, s.max_overlap);
  EXPECT_LT(s.max_overlap, 1e-2);
  EXPECT_GE(s.g_peak_r, 1.0);
  EXPECT_LE(s.g_peak_r, 1.05);
  EXPECT_GE(s.median_nn_distance, 1.0);
  EXPECT_LE(s.median_nn_distance, 1.01);
}

TEST(BedProtocol, IdentifierIsStable) {
  // Pinned: a change of this value means every stored bed id changes (bump the version tag).
  EXPECT_EQ(bed_protocol_id(BedProtocol{}, Material{}), default_bed().bed.id);
  EXPECT_EQ(default_bed().bed.id, "bae23a3711b56512");
  BedProtocol p;
  p.seed = 2;
  EXPECT_NE(bed_protocol_id(p, Material{}), default_bed().bed.id);
  Material m;
  m.k_n_dyn_cm *= 2;
  EXPECT_NE(bed_protocol_id(BedProtocol{}, m), default_bed().bed.id);
}

TEST(BedProtocol, DeterministicAndSeeded) {
  const Bed a = build_bed(small(), Material{});
  const Bed b = build_bed(small(), Material{});
  EXPECT_TRUE(identical(a, b));
  EXPECT_EQ(a.id, b.id);
  const Bed c = build_bed(small(8), Material{});
  EXPECT_FALSE(identical(a, c));
  EXPECT_NE(a.id, c.id);
  EXPECT_TRUE(identical(a, make_bed_for_seed(7, 300, Material{})));
}

TEST(BedProtocol, SmallBedWorks) {
  BedBuildLog lg;
  const Bed bed = build_bed(small(), Material{}, &lg);
  ASSERT_EQ(bed.size(), 300u);
  EXPECT_NEAR(bed.packing_fraction(), 0.600, 1e-12);
  EXPECT_NEAR(bed.box.Lz_d_L / bed.box.Lx_d_L, 36.0 / 20.0, 1e-12);
  const BedStats s = compute_bed_stats(bed);
  EXPECT_LT(s.max_overlap, 1e-2);
  EXPECT_GE(s.median_nn_distance, 1.0);
  EXPECT_LE(s.median_nn_distance, 1.01);
  EXPECT_TRUE(lg.stages[3].converged);
}

TEST(BedProtocol, BoundaryOnlyScalingDiffersFromAffine) {
  BedProtocol p = small();
  p.affine = false;
  const Bed b = build_bed(p, Material{});
  const Bed a = build_bed(small(), Material{});
  EXPECT_FALSE(b.protocol.affine);
  EXPECT_TRUE(a.protocol.affine);
  EXPECT_FALSE(identical(a, b));
  EXPECT_NE(a.id, b.id);
  EXPECT_NEAR(b.packing_fraction(), 0.600, 1e-12);  // same box either way
  EXPECT_LT(compute_bed_stats(b).max_overlap, 1e-2);
}

TEST(BedProtocol, InvalidProtocolsAreRefused) {
  BedProtocol p;
  p.n_bed = 0;
  expect_refused(p, "n_bed");
  p = BedProtocol{};
  p.phi_initial = 0.7;
  expect_refused(p, "phi_initial");
  p = BedProtocol{};
  p.phi_max = 0.05;  // below phi_initial
  expect_refused(p, "phi_max");
  p = BedProtocol{};
  p.phi_final = 0.66;  // above phi_max
  expect_refused(p, "phi_final");
  p = BedProtocol{};
  p.strain_compress = 0;
  expect_refused(p, "strain_compress");
  p = BedProtocol{};
  p.strain_decompress = -2e-4;
  expect_refused(p, "strain_decompress");
  p = BedProtocol{};
  p.dt_fraction = 0;
  expect_refused(p, "dt_fraction");
  p = BedProtocol{};
  p.gamma_b_fraction = -0.1;
  expect_refused(p, "gamma_b_fraction");
  p = BedProtocol{};
  p.relax_ke_pe_ratio = 0;
  expect_refused(p, "relax_ke_pe_ratio");
  p = BedProtocol{};
  p.max_relax_steps = -1;
  expect_refused(p, "max_relax_steps");
  p = BedProtocol{};
  p.aspect_y = std::nan("");
  expect_refused(p, "aspect_y");
  // Too few spheres for a periodic box wider than two interaction ranges.
  p = BedProtocol{};
  p.n_bed = 10;
  expect_refused(p, "n_bed");
  // An overdamped bed-bed contact.
  Material m;
  m.gamma_n_g_s = 1e3;
  EXPECT_THROW(build_bed(small(), m), InputError);
}
