// Every width of the one step (several rods per vector register, src/dem/rod_block.hpp) against
// the scalar one: bitwise the same rods, whatever the instruction set and whatever rods share a
// block, for every normal law with and without friction (each test written once, instantiated
// per law).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <ostream>
#include <string>

#include "bed/bed_protocol.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_block.hpp"
#include "dem_fixtures.hpp"

using namespace rodperc;

namespace {
using rodperc::testing::same_rod;
using rodperc::testing::small_bed;

// Rods dropped just above the bed, short windows, a high threshold: within 3 T rods enter,
// collide, percolate, stop and some freeze, at different times, so lanes are refilled while
// others run and stopped rods take the step-by-step bookkeeping.
// A normal law with or without friction.
struct Law {
  ContactModel contact;
  double mu;
  const char* name;
};
void PrintTo(const Law& law, std::ostream* os) { *os << law.name; }
constexpr Law kLaws[] = {{ContactModel::Hooke, 0.0, "HookeFrictionless"},
                         {ContactModel::Hooke, 0.3, "HookeFriction"},
                         {ContactModel::Hertz, 0.0, "HertzFrictionless"},
                         {ContactModel::Hertz, 0.3, "HertzFriction"}};

TaskInput task(int rods, DemPath path, double Lstar = 0.71, const Law& law = kLaws[0]) {
  TaskInput in = rodperc::testing::task_r7(rods, 3, Lstar, 5);
  in.run.drop_gap_d_L = 0.6;
  in.run.trap_window_T = 0.25;
  in.run.confirm_window_T = 0.05;
  // Below 0.3 V: a rod dropped at rest reaches it 0.05 T after its first window ends, so that
  // a rod would be frozen in the air at the confirm window by the rounding of dt.
  in.run.trap_threshold_V = 0.28;
  in.run.trace_rods = 10;
  in.run.contact = law.contact;
  in.run.mu = law.mu;
  in.dem_path = path;
  return in;
}

// Rods [from, ...) of a against rods [from - offset_b, ...) of b.
void expect_same_rods(const TaskResult& a, const TaskResult& b, int from = 0, int offset_b = 0) {
  ASSERT_EQ(a.n_samples, b.n_samples);
  const int n = static_cast<int>(a.rods.size());
  ASSERT_EQ(static_cast<int>(b.rods.size()) + offset_b, n);
  const std::size_t ns = static_cast<std::size_t>(a.n_samples);
  for (int i = from; i < n; ++i) {
    EXPECT_TRUE(same_rod(a.rods[i], b.rods[i - offset_b])) << "rod " << i;
    for (const auto p :
         {&TaskResult::traj_z_d_L, &TaskResult::traj_theta_deg, &TaskResult::traj_vz_V}) {
      const float* x = (a.*p).data() + i * ns;
      const float* y = (b.*p).data() + (i - offset_b) * ns;
      EXPECT_EQ(std::memcmp(x, y, ns * sizeof(float)), 0) << "trajectory of rod " << i;
    }
  }
}

void expect_same_task(const TaskResult& a, const TaskResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.failure_reason, b.failure_reason);
  expect_same_rods(a, b);
  EXPECT_EQ(std::memcmp(&a.perc, &b.perc, sizeof(PercolatingStats)), 0);
  EXPECT_EQ(a.contact_points, b.contact_points);
  EXPECT_EQ(a.trace_x_d_L, b.trace_x_d_L);
  EXPECT_EQ(a.trace_uz, b.trace_uz);
  EXPECT_EQ(a.rod_steps, b.rod_steps);
  EXPECT_EQ(a.steps, b.steps);
}

struct Isa {
  const char* name;
  const char* cpu_feature;
  int lanes;
};
constexpr Isa kIsas[] = {{"sse2", "sse2", 2}, {"avx2", "avx2", 4}, {"avx512", "avx512f", 8}};

class ScopedIsa {
 public:
  explicit ScopedIsa(const char* isa) { setenv("RODPERC_SIMD_ISA", isa, 1); }
  ~ScopedIsa() { unsetenv("RODPERC_SIMD_ISA"); }
};

bool cpu_supports(const char* feature) {
  __builtin_cpu_init();
  const std::string f = feature;
  if (f == "sse2") return __builtin_cpu_supports("sse2");
  if (f == "avx2") return __builtin_cpu_supports("avx2");
  return __builtin_cpu_supports("avx512f");
}

class DemWidths : public ::testing::TestWithParam<Law> {
 protected:
  TaskInput task_of(int rods, DemPath path, double Lstar = 0.71) const {
    return task(rods, path, Lstar, GetParam());
  }
  // The scalar run of 300 rods, once per law.
  const TaskResult& scalar_300() const {
    static std::map<std::string, TaskResult> runs;
    auto it = runs.find(GetParam().name);
    if (it == runs.end())
      it =
          runs.emplace(GetParam().name, run_task(small_bed(), task_of(300, DemPath::Scalar))).first;
    return it->second;
  }
};
}  // namespace

TEST_P(DemWidths, TaskExercisesFreezesAndContacts) {
  const TaskResult& s = scalar_300();
  ASSERT_EQ(s.status, "done");
  int frozen = 0, trapped = 0, entered = 0;
  for (const RodResult& r : s.rods) {
    frozen += r.frozen;
    trapped += r.trapped;
    entered += r.entry_time_T >= 0;
  }
  // Lanes are refilled at different steps only if rods end at different times.
  EXPECT_GE(frozen, 2);
  EXPECT_GT(trapped, 50);
  EXPECT_GT(entered, 250);
  EXPECT_GT(s.perc.samples, 0);
  EXPECT_EQ(s.dem_lanes, 0);
}

TEST_P(DemWidths, EveryInstructionSetGivesTheScalarResultsBitwise) {
  int ran = 0;
  for (const Isa& isa : kIsas) {
    if (!cpu_supports(isa.cpu_feature)) continue;
    ScopedIsa scoped(isa.name);
    const TaskResult v = run_task(small_bed(), task_of(300, DemPath::Simd));
    EXPECT_EQ(v.dem_lanes, isa.lanes) << isa.name;
    expect_same_task(scalar_300(), v);
    ++ran;
  }
  EXPECT_GE(ran, 1);
}

TEST_P(DemWidths, RodResultDoesNotDependOnItsBlockMates) {
  // [7, 300) puts every rod beside other rods than [0, 300) does, and shifts its lane.
  const TaskResult all = run_task(small_bed(), task_of(300, DemPath::Simd));
  const TaskResult tail = run_task(small_bed(), task_of(300, DemPath::Simd), 7, 300);
  expect_same_rods(all, tail, 7, 7);
}

TEST_P(DemWidths, LongRodsAgreeToo) {
  // n = 11 at L* = 1: longer candidate lists, more constituents per filter hit.
  const TaskResult s = run_task(small_bed(), task_of(64, DemPath::Scalar, 1.0));
  const TaskResult v = run_task(small_bed(), task_of(64, DemPath::Simd, 1.0));
  EXPECT_GT(v.dem_lanes, 0);
  expect_same_task(s, v);
}

TEST_P(DemWidths, NumericalFailureIsReportedAsByTheScalarPath) {
  // An absurd time step: runaway overlaps. The SIMD run falls back to the scalar path.
  TaskInput a = task_of(40, DemPath::Scalar);
  a.run.dt_fraction = 20;
  TaskInput b = a;
  b.dem_path = DemPath::Simd;
  const TaskResult s = run_task(small_bed(), a);
  const TaskResult v = run_task(small_bed(), b);
  ASSERT_EQ(s.status, "failed");
  EXPECT_EQ(v.status, "failed");
  EXPECT_EQ(v.failure_reason, s.failure_reason);
  EXPECT_EQ(v.rods.size(), s.rods.size());
  EXPECT_EQ(v.dem_lanes, 0);  // the result is the scalar path's
}

INSTANTIATE_TEST_SUITE_P(EveryLaw, DemWidths, ::testing::ValuesIn(kLaws),
                         [](const ::testing::TestParamInfo<Law>& i) { return i.param.name; });

TEST(DemSimd, FrictionAndHertzRunInVectorLanes) {
  for (const Law& law : kLaws) {
    TaskInput in = task(8, DemPath::Simd, 0.71, law);
    in.run.t_end_T = 0.3;
    EXPECT_GT(run_task(small_bed(), in).dem_lanes, 0) << law.name;
  }
}

TEST(DemSimd, HertzAndFrictionChangeTheRods) {
  // Each law is its own physics: no two of the four give the same trapped rods.
  std::vector<TaskResult> r;
  for (const Law& law : kLaws)
    r.push_back(run_task(small_bed(), task(60, DemPath::Simd, 0.71, law)));
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = i + 1; j < r.size(); ++j) {
      int same = 0;
      for (std::size_t k = 0; k < r[i].rods.size(); ++k)
        same += r[i].rods[k].trap_depth_d_L == r[j].rods[k].trap_depth_d_L;
      EXPECT_LT(same, 50) << kLaws[i].name << " vs " << kLaws[j].name;
    }
}

TEST(DemSimd, ProgressCountsRodsInOrderOnce) {
  std::vector<int> seen;
  run_task(small_bed(), task(30, DemPath::Simd), 0, -1, [&](int k) { seen.push_back(k); });
  ASSERT_FALSE(seen.empty());
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1], seen[i]);
  EXPECT_EQ(seen.back(), 30);
}
