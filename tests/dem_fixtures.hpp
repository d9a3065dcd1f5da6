#pragma once
// Hand-made beds and one-rod drivers for the DEM tests.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "bed/bed_protocol.hpp"
#include "dem/rod_integrator.hpp"
#include "dem/task.hpp"

namespace rodperc::testing {

// The 300-sphere bed of seed 1 (built once per test binary, about a second).
inline const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 300, Material{});
  return bed;
}

// A task at R = 7 with the paper's n for L*.
inline TaskInput task_r7(int rods, double t_end_T, double Lstar, std::uint64_t seed) {
  TaskInput in;
  in.size_ratio = 7;
  in.A = Lstar * 7;
  in.n = kAutoN;
  in.seed = seed;
  in.run.n_rods = rods;
  in.run.t_end_T = t_end_T;
  return in;
}

}  // namespace rodperc::testing

namespace rodperc {
// gtest prints a kernel parameter by its instruction set.
inline void PrintTo(const LaneKernel& k, std::ostream* os) { *os << k.isa; }
}  // namespace rodperc

namespace rodperc::testing {

// Every width of the step this CPU runs: the scalar kernel and each instruction set's. Tests
// written once on RodIntegrator or run_task run on each (TEST_P over these).
inline std::vector<LaneKernel> lane_kernels() {
  __builtin_cpu_init();
  std::vector<LaneKernel> k = {lane_kernel_scalar(), lane_kernel_sse2()};
  if (__builtin_cpu_supports("avx2")) k.push_back(lane_kernel_avx2());
  if (__builtin_cpu_supports("avx512f")) k.push_back(lane_kernel_avx512());
  return k;
}

// The width a test's RodIntegrators run on: the scalar kernel, or the parameter of an
// OnEveryWidth fixture (set in SetUp), so one test body runs on every width.
inline LaneKernel& current_kernel() {
  static LaneKernel k = lane_kernel_scalar();
  return k;
}
class OnEveryWidth : public ::testing::TestWithParam<LaneKernel> {
 protected:
  void SetUp() override { current_kernel() = GetParam(); }
  void TearDown() override { current_kernel() = lane_kernel_scalar(); }
};
inline std::string kernel_name(const ::testing::TestParamInfo<LaneKernel>& info) {
  return info.param.isa;
}

// Bitwise, NaN padding included.
inline bool same_rod(const RodResult& a, const RodResult& b) {
  return std::memcmp(&a, &b, sizeof(RodResult)) == 0;
}

inline Bed bed_of(PeriodicBox box, const std::vector<std::array<double, 3>>& centres,
                  double d = 1.0) {
  Bed b;
  b.box = box;
  for (const auto& c : centres) {
    b.x.push_back(box.wrap_x(c[0]));
    b.y.push_back(box.wrap_y(c[1]));
    b.z.push_back(box.wrap_z(c[2]));
    b.d.push_back(d);
  }
  b.id = "test";
  return b;
}

// Head-on hit of a sphere on a fixed bed sphere without gravity: returns v_out / v_in and the
// number of steps in contact.
struct Collision {
  double e;
  int contact_steps;
};

// `phase` in [0, 1) sets where in a time step the contact begins.
inline Collision head_on(double R, bool clip, double phase = 0.5) {
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(R, 1, 1, mat);
  const Bed bed = bed_of({10, 10, 10}, {{{5, 5, -5}}});
  const BedImageGrid grid(bed);
  DynamicsParams p = make_dynamics(g, mat, clip, 0.08, 0.5);
  p.gravity = 0;
  RodIntegrator integ(grid, g, p, rodperc::testing::current_kernel());
  RodState s;
  s.r[0] = 5;
  s.r[1] = 5;
  s.r[2] = -5 + 0.5 * (1 + g.d_S_d_L) + (10 + phase) * g.dt_T;
  s.v[2] = -1.0;
  integ.reset(s);
  int in_contact = 0;
  bool touched = false;
  for (int i = 0; i < 100000; ++i) {
    integ.step();
    if (integ.contacts() > 0) {
      touched = true;
      ++in_contact;
    } else if (touched) {
      break;
    }
  }
  return {integ.state().v[2] / 1.0, in_contact};
}

}  // namespace rodperc::testing
