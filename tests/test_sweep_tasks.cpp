// Task tables: deterministic expansion order, n = auto, skip_invalid, stable and unique ids,
// one bed per seed, cost estimates and largest-first dispatch.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "bed/bed_parameters.hpp"
#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "core/material_parameters.hpp"
#include "dem/run_parameters.hpp"
#include "geometry/rod_geometry.hpp"
#include "sweep/grid_axis.hpp"
#include "sweep/task_table.hpp"

namespace rodperc {
namespace {

TaskTable table_of(const std::string& text) { return expand(SweepSpec::parse(text)); }

std::string refusal(const std::string& text) {
  try {
    table_of(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return "";
}

TEST(SweepTasks, Fnv1aMatchesTheReferenceVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(hex16(0x00ab), "00000000000000ab");
}

// If this fails, the hashing or the canonical task JSON changed: every store and manifest
// written before names its tasks differently. Change it only on purpose (and bump
// "rodperc_task" in task_canonical_json when the meaning of an input changes).
TEST(SweepTasks, IdOfTheDefaultTaskIsPinned) {
  const Task t = make_task(TaskInput{}, BedProtocol{});
  // Store format 4: mu, kt_ratio and gammat_ratio (friction) joined the canonical inputs
  // (3: trace_rods; 2: arrest, drop gap, mass model). The frictionless results are unchanged.
  EXPECT_EQ(t.id, "c815bfcbdd113600");
  EXPECT_EQ(t.id.size(), 16u);
  const Task again = make_task(TaskInput{}, BedProtocol{}, 7);
  EXPECT_EQ(again.id, t.id);  // the id does not depend on the position
}

// The sweep reads, writes and hashes exactly the fields of the parameter tables
// (material_parameters, run_parameters, bed_parameters). A field added to one of these structs
// but not to its table would be silently left at its default and left out of the task id: this
// size check catches that (update it together with the table).
TEST(SweepTasks, ParameterTablesCoverTheStructs) {
  EXPECT_EQ(sizeof(Material), 40u) << "add the new Material field to material_parameters()";
  EXPECT_EQ(sizeof(RunParams), 184u) << "add the new RunParams field to run_parameters()";
  EXPECT_EQ(sizeof(BedProtocol), 120u) << "add the new BedProtocol field to bed_parameters()";
  EXPECT_EQ(material_parameters().size(), 5u);
  EXPECT_EQ(run_parameters().size(), 25u);  // 24 + contact
  EXPECT_EQ(bed_parameters().size(), 14u);  // all but the seed
  EXPECT_EQ(material_to_json(Material{}).size(), 5u);
  // contact (Hooke by default) enters only when not Hooke: the ids of older stores stay.
  EXPECT_EQ(run_to_json(RunParams{}).size(), 24u);  // 21 + mu, kt_ratio, gammat_ratio
  EXPECT_EQ(bed_to_json(BedProtocol{}).size(), 14u);
}

// Grid order: R outermost, then L* (or A), then n, then seed; explicit tasks after.
TEST(SweepTasks, ExpansionOrder) {
  const TaskTable t = table_of(R"({"grid": {"R": [7, 8], "Lstar": [0.43, 1.0], "n": [16, "auto"],
      "seeds": [3, 1]}, "tasks": [{"R": 10, "A": 1, "seed": 9}]})");
  ASSERT_EQ(t.tasks.size(), 2u * 2u * 2u * 2u + 1u);
  int k = 0;
  for (double R : {7.0, 8.0})
    for (double L : {0.43, 1.0})
      for (int n : {16, kAutoN})
        for (std::uint64_t seed : {3u, 1u}) {
          const Task& task = t.tasks[static_cast<std::size_t>(k)];
          EXPECT_EQ(task.index, k);
          EXPECT_EQ(task.input.size_ratio, R);
          EXPECT_EQ(task.Lstar, L);
          EXPECT_EQ(task.input.A, round12(L * R));
          EXPECT_EQ(task.input.n, n == kAutoN ? auto_constituents(L * R) : n);
          EXPECT_EQ(task.input.seed, seed);
          EXPECT_EQ(task.origin, "/grid");
          ++k;
        }
  EXPECT_EQ(t.tasks.back().origin, "/tasks/0");
  EXPECT_EQ(t.tasks.back().input.n, 1);  // A = 1: a sphere by the paper's rule
  EXPECT_EQ(t.tasks.back().input.seed, 9u);
  // The same file expands identically every time.
  const TaskTable u = table_of(R"({"grid": {"R": [7, 8], "Lstar": [0.43, 1.0], "n": [16, "auto"],
      "seeds": [3, 1]}, "tasks": [{"R": 10, "A": 1, "seed": 9}]})");
  for (std::size_t i = 0; i < t.tasks.size(); ++i) EXPECT_EQ(t.tasks[i].id, u.tasks[i].id);
}

TEST(SweepTasks, AutoNFollowsThePapersRule) {
  const TaskTable t = table_of(R"({"grid": {"R": [7], "A": [1, 3.01, 4.99, 5, 7]}})");
  ASSERT_EQ(t.tasks.size(), 5u);
  EXPECT_EQ(t.tasks[0].input.n, 1);
  EXPECT_EQ(t.tasks[1].input.n, 5);
  EXPECT_EQ(t.tasks[2].input.n, 5);
  EXPECT_EQ(t.tasks[3].input.n, 11);
  EXPECT_EQ(t.tasks[4].input.n, 11);
  // The sphere limit written as L* = 1/R (rounded) is the same task as A = 1.
  const TaskTable s = table_of(R"({"grid": {"R": [7], "Lstar": [0.142857142857]}})");
  EXPECT_EQ(s.tasks.at(0).input.n, 1);
  EXPECT_EQ(s.tasks.at(0).id, t.tasks[0].id);
}

TEST(SweepTasks, InvalidCombinationsAreRefusedOrSkipped) {
  const std::string grid = R"("grid": {"R": [5, 7], "Lstar": [0.1, 0.43], "seeds": {"count": 3}})";
  const std::string msg = refusal("{" + grid + "}");
  EXPECT_EQ(msg.rfind("/grid/Lstar/0: L* = 0.1 with R = 5 (/grid/R/0), n = auto: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("skip_invalid"), std::string::npos);

  const TaskTable t = table_of("{" + grid + R"(, "skip_invalid": true})");
  EXPECT_EQ(t.tasks.size(), 2u * 3u);  // L* = 0.43 at both R, three seeds
  ASSERT_EQ(t.skipped.size(), 2u);     // L* = 0.1 at both R (A < 1)
  EXPECT_EQ(t.skipped[0].rfind("/grid/Lstar/0: L* = 0.1 with R = 5", 0), 0u);
  for (std::size_t i = 0; i < t.tasks.size(); ++i) EXPECT_EQ(t.tasks[i].index, static_cast<int>(i));

  // n < A is a geometry error too.
  EXPECT_EQ(refusal(R"({"grid": {"R": [7], "Lstar": [1], "n": [5]}})").rfind("/grid/Lstar/0: ", 0),
            0u);
  // An explicit task is what the user asked for: refused even with skip_invalid.
  const std::string ex =
      refusal(R"({"tasks": [{"R": 7, "Lstar": 1, "n": 5}], "skip_invalid": true})");
  EXPECT_EQ(ex.rfind("/tasks/0: ", 0), 0u) << ex;
}

TEST(SweepTasks, IdsAreUniqueAndDuplicatesRefused) {
  const TaskTable t =
      expand(SweepSpec::from_file(std::string(RODPERC_SOURCE_DIR) + "/sweeps/phase_diagram.json"));
  std::set<std::string> ids;
  for (const auto& task : t.tasks) ids.insert(task.id);
  EXPECT_EQ(ids.size(), t.tasks.size());

  // L* = 0.43 at R = 7 and A = 3.01 are the same task.
  const std::string msg = refusal(
      R"({"grid": {"R": [7], "Lstar": [0.43], "n": [5]}, "tasks": [{"R": 7, "A": 3.01, "n": 5}]})");
  EXPECT_EQ(msg.rfind("/tasks/0: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("same inputs as task 0 from /grid"), std::string::npos) << msg;
  // Two grids overlapping in one point.
  EXPECT_NE(
      refusal(R"({"grid": [{"R": [7, 8], "A": [1]}, {"R": [8], "A": [1]}]})").find("same inputs"),
      std::string::npos);
}

TEST(SweepTasks, IdsChangeWithEveryPhysicalInput) {
  const Task base = make_task(TaskInput{}, BedProtocol{});
  std::set<std::string> ids{base.id};
  auto differs = [&](TaskInput in, BedProtocol bed) {
    const std::string id = make_task(in, bed).id;
    EXPECT_TRUE(ids.insert(id).second);
  };
  TaskInput in;
  BedProtocol bed;
  in.size_ratio = 8, differs(in, bed), in = TaskInput{};
  in.A = 3.5, differs(in, bed), in = TaskInput{};
  in.n = 11, differs(in, bed), in = TaskInput{};
  in.seed = 2, differs(in, bed), in = TaskInput{};
  in.material.k_n_dyn_cm = 2e5, differs(in, bed), in = TaskInput{};
  in.run.t_end_T = 100, differs(in, bed), in = TaskInput{};
  in.run.clip_attractive = true, differs(in, bed), in = TaskInput{};
  in.run.mu = 0.5, differs(in, bed), in = TaskInput{};
  in.run.kt_ratio = 0.5, differs(in, bed), in = TaskInput{};
  in.run.n_rods = 999, differs(in, bed), in = TaskInput{};
  bed.n_bed = 2000, differs(in, bed), bed = BedProtocol{};
  bed.affine = false, differs(in, bed), bed = BedProtocol{};
  // The protocol's own seed is ignored: a task's bed always has the task's seed.
  bed.seed = 99;
  EXPECT_EQ(make_task(in, bed).id, base.id);
}

TEST(SweepTasks, OneBedPerSeed) {
  const TaskTable t = table_of(R"({"bed": {"n_bed": 400},
      "grid": {"R": [7, 10], "Lstar": [0.43, 1.0], "seeds": {"count": 3, "first": 5}}})");
  const auto beds = t.beds();
  ASSERT_EQ(beds.size(), 3u);
  for (std::size_t i = 0; i < beds.size(); ++i) {
    EXPECT_EQ(beds[i].protocol.seed, 5u + i);
    EXPECT_EQ(beds[i].protocol.n_bed, 400);
    EXPECT_EQ(beds[i].id, bed_protocol_id(beds[i].protocol, Material{}));
  }
  for (const auto& task : t.tasks) {
    EXPECT_EQ(task.bed.protocol.seed, task.input.seed);
    EXPECT_EQ(task.bed.id, beds[task.input.seed - 5].id);
  }
}

TEST(SweepTasks, CostIsRodsTimesSteps) {
  const TaskTable t = table_of(R"({"run": {"n_rods": 100, "t_end_T": 10},
      "grid": {"R": [7, 10], "Lstar": [0.43]}})");
  for (const auto& task : t.tasks) {
    const RodGeometry g =
        RodGeometry::from_A(task.input.size_ratio, task.input.A, task.input.n, Material{});
    EXPECT_EQ(task.est_rod_steps, 100 * static_cast<std::int64_t>(std::ceil(10 / g.dt_T)));
  }
  // docs/physics.md sections 1 and 10: about 20,100 steps per T at R = 7, 32,700 at R = 10.
  EXPECT_NEAR(static_cast<double>(t.tasks[0].est_rod_steps), 100 * 10 * 20100.0, 100 * 10 * 100.0);
  EXPECT_NEAR(static_cast<double>(t.tasks[1].est_rod_steps), 100 * 10 * 32700.0, 100 * 10 * 100.0);
  EXPECT_EQ(t.total_est_rod_steps(), t.tasks[0].est_rod_steps + t.tasks[1].est_rod_steps);
}

TEST(SweepTasks, DispatchLargestFirstTiesByIndex) {
  // R = 10 has the smallest time step, so the most steps; more rods cost more.
  const TaskTable t = table_of(R"({"grid": {"R": [7, 10], "Lstar": [0.43, 1.0], "seeds": [1, 2]},
      "tasks": [{"R": 7, "A": 1}]})");
  const auto order = t.dispatch_order();
  ASSERT_EQ(order.size(), t.tasks.size());
  EXPECT_EQ(order, (std::vector<int>{4, 5, 6, 7, 0, 1, 2, 3, 8}));
  for (std::size_t i = 1; i < order.size(); ++i) {
    const Task& a = t.tasks[static_cast<std::size_t>(order[i - 1])];
    const Task& b = t.tasks[static_cast<std::size_t>(order[i])];
    EXPECT_TRUE(a.est_rod_steps > b.est_rod_steps ||
                (a.est_rod_steps == b.est_rod_steps && a.index < b.index));
  }
  EXPECT_EQ(t.find(t.tasks[3].id), &t.tasks[3]);
  EXPECT_EQ(t.find("0000000000000000"), nullptr);
}

// -0 and 0 are the same physics bit for bit, so they are the same task: the same id, the same
// canonical inputs, whether -0 comes from a sweep's run, its grid, an explicit task or
// `rodperc run --mu -0` (make_task).
TEST(SweepTasks, MinusZeroGivesTheIdOfZero) {
  const TaskTable zero = table_of(R"({"grid": {"R": [7], "Lstar": [0.43], "seeds": [1, 2]}})");
  for (const char* text :
       {R"({"run": {"mu": -0.0}, "grid": {"R": [7], "Lstar": [0.43], "seeds": [1, 2]}})",
        R"({"grid": {"R": [7], "Lstar": [0.43], "mu": [-0.0], "seeds": [1, 2]}})",
        R"({"run": {"percolating_depth_d_L": 1, "mu": -0}, "grid": {"R": [7], "Lstar": [0.43],
            "seeds": [1, 2]}})"}) {
    const TaskTable t = table_of(text);
    ASSERT_EQ(t.tasks.size(), 2u) << text;
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(t.tasks[i].id, zero.tasks[i].id) << text;
      EXPECT_FALSE(std::signbit(t.tasks[i].input.run.mu)) << text;
    }
  }
  const TaskTable expl = table_of(R"({"tasks": [{"R": 7, "Lstar": 0.43, "run": {"mu": -0.0}}]})");
  EXPECT_EQ(expl.tasks.at(0).id, zero.tasks[0].id);
  TaskInput in;
  in.run.mu = -0.0;
  in.run.confirm_window_T = -0.0;
  TaskInput plain;
  plain.run.confirm_window_T = 0.0;
  EXPECT_EQ(make_task(in, BedProtocol{}).id, make_task(plain, BedProtocol{}).id);
  EXPECT_EQ(task_id(in, BedProtocol{}), task_id(plain, BedProtocol{}));
  EXPECT_FALSE(std::signbit(make_task(in, BedProtocol{}).input.run.mu));
  BedProtocol bz;
  bz.gamma_b_fraction = -0.0;
  BedProtocol b0;
  b0.gamma_b_fraction = 0.0;
  EXPECT_EQ(make_task(TaskInput{}, bz).id, make_task(TaskInput{}, b0).id);
  EXPECT_EQ(make_task(TaskInput{}, bz).bed.id, make_task(TaskInput{}, b0).bed.id);
}

// Every floating-point input that can be 0 enters the id as 0 when it is -0: each such key of the
// parameter tables (walked from sweep_key_bounds, so a new key is covered by itself) in a
// sweep's section and, for run keys, in an explicit task's override; then each double of the
// three structs set to -0 in code, as `rodperc run` and the manifest reader build them.
TEST(SweepTasks, MinusZeroInEveryIdInputGivesTheIdOfZero) {
  int keys = 0;
  for (const SweepKeyBounds& k : sweep_key_bounds()) {
    const bool zero_allowed =
        (k.lo < 0 || (k.lo == 0 && !k.lo_open)) && (k.hi > 0 || (k.hi == 0 && !k.hi_open));
    if (k.integer || !zero_allowed) continue;
    ++keys;
    const std::string section = k.path.substr(1, k.path.find('/', 1) - 1);
    const std::string key = k.path.substr(k.path.find('/', 1) + 1);
    auto ids = [&](const char* value) {
      std::vector<std::string> out;
      const std::string grid =
          R"("skip_invalid": true, "grid": {"R": [7, 3.3], "Lstar": [0.54, 2.9], "seeds": [0, 1]})";
      for (const Task& t :
           table_of("{\"" + section + "\": {\"" + key + "\": " + value + "}, " + grid + "}").tasks)
        out.push_back(t.id);
      if (section == "run")
        out.push_back(table_of(std::string(R"({"tasks": [{"R": 7, "Lstar": 0.43, "run": {)") +
                               "\"" + key + "\": " + value + "}}]}")
                          .tasks.at(0)
                          .id);
      return out;
    };
    EXPECT_EQ(ids("-0.0"), ids("0.0")) << k.path;
  }
  EXPECT_GE(keys, 5);  // mu, gamma_n_g_s, confirm_window_T, skin_d_L, gamma_b_fraction, ...

  // In code: every double of the inputs, one at a time.
  auto same_id = [](auto set) {
    TaskInput in, in0;
    BedProtocol bed, bed0;
    set(in, bed, -0.0);
    set(in0, bed0, 0.0);
    // make_task refuses some zeros (a material of zero density has no geometry): both alike.
    auto made = [](const TaskInput& i, const BedProtocol& b) {
      try {
        return make_task(i, b).id;
      } catch (const InputError& e) {
        return std::string("refused: ") + e.what();
      }
    };
    return task_id(in, bed) == task_id(in0, bed0) && made(in, bed) == made(in0, bed0) &&
           task_canonical_json(in, bed).dump().find("-0.0") == std::string::npos;
  };
#define RP_ZERO(expr)                                                 \
  EXPECT_TRUE(same_id([](TaskInput& in, BedProtocol& bed, double z) { \
    (void)in, (void)bed;                                              \
    expr = z;                                                         \
  })) << #expr
  RP_ZERO(in.material.d_L_cm);
  RP_ZERO(in.material.rho_g_cm3);
  RP_ZERO(in.material.k_n_dyn_cm);
  RP_ZERO(in.material.gamma_n_g_s);
  RP_ZERO(in.material.g_cm_s2);
  RP_ZERO(in.run.t_end_T);
  RP_ZERO(in.run.sample_dt_T);
  RP_ZERO(in.run.trap_window_T);
  RP_ZERO(in.run.trap_threshold_V);
  RP_ZERO(in.run.confirm_window_T);
  RP_ZERO(in.run.percolating_vz_V);
  RP_ZERO(in.run.percolating_depth_d_L);
  RP_ZERO(in.run.skin_d_L);
  RP_ZERO(in.run.max_overlap_fraction);
  RP_ZERO(in.run.eps_arrest_d_L);
  RP_ZERO(in.run.rest_time_T);
  RP_ZERO(in.run.arrest_resolution_T);
  RP_ZERO(in.run.unpause_descent_d_L);
  RP_ZERO(in.run.mu);
  RP_ZERO(in.run.kt_ratio);
  RP_ZERO(in.run.gammat_ratio);
  RP_ZERO(bed.phi_initial);
  RP_ZERO(bed.aspect_x);
  RP_ZERO(bed.aspect_y);
  RP_ZERO(bed.aspect_z);
  RP_ZERO(bed.strain_compress);
  RP_ZERO(bed.phi_max);
  RP_ZERO(bed.strain_decompress);
  RP_ZERO(bed.phi_final);
  RP_ZERO(bed.dt_fraction);
  RP_ZERO(bed.gamma_b_fraction);
  RP_ZERO(bed.relax_ke_pe_ratio);
#undef RP_ZERO
}

// One expansion of a range serves every reader (the sweep's grid axes, `rodperc pores
// --trap-R`): each point rounded to 12 significant digits, `to` reached despite round-off.
TEST(SweepTasks, RangesExpandToRoundedPoints) {
  EXPECT_EQ(expand_range(5.5, 7.0, 0.1).size(), 16u);
  EXPECT_EQ(expand_range(5.5, 7.0, 0.1)[6], 6.1);  // 5.5 + 6 * 0.1 = 6.1000000000000005
  EXPECT_EQ(expand_range(0.1, 0.5, 0.1), (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5}));
  EXPECT_EQ(expand_range(6.464101615137754, 6.7, 0.1),
            (std::vector<double>{6.46410161514, 6.56410161514, 6.66410161514}));
  EXPECT_EQ(expand_range_count(0.1, 1.0, 4), (std::vector<double>{0.1, 0.4, 0.7, 1.0}));
  EXPECT_EQ(expand_range_count(2.5, 9.0, 1), (std::vector<double>{2.5}));
  const SweepSpec s = SweepSpec::parse(
      R"({"grid": {"R": {"from": 5.5, "to": 7.0, "step": 0.1}, "A": [1], "n": [1]}})");
  EXPECT_EQ(s.grids.at(0).R, expand_range(5.5, 7.0, 0.1));
}

// expand() serialises a task's canonical JSON once per combination and splices each seed in:
// every id must be the one task_id gives (seed 0, large seeds and 2^64 - 1, the splice's own
// marker, included).
TEST(SweepTasks, ExpandedIdsAreTheIdsOfTheirInputs) {
  for (
      const char* text :
      {R"({"skip_invalid": true, "grid": {"R": [7, 8.5], "Lstar": [0.43, 1], "n": [5, 11], "mu": [0, 0.25],
            "seeds": [0, 1, 9, 10, 123456789]}})",
       R"({"grid": {"R": [7], "A": [1, 3.01], "seeds": {"count": 20,
            "first": 18446744073709551596}}})"}) {
    const TaskTable t = table_of(text);
    ASSERT_FALSE(t.tasks.empty());
    for (const Task& task : t.tasks) {
      EXPECT_EQ(task.id, task_id(task.input, task.bed.protocol)) << task.input.seed;
      EXPECT_EQ(task.id, make_task(task.input, task.bed.protocol, task.index).id);
    }
  }
}

// The validator's largest seed count: beds(), the unique-id check and the expansion use sets,
// never a scan per task (quadratic: minutes for 10^6 seeds in `plan`). 10^5 here.
TEST(SweepTasks, ManySeedsExpandWithOneBedEach) {
  const TaskTable t = table_of(
      R"({"bed": {"n_bed": 30}, "grid": {"R": [7], "Lstar": [0.43], "seeds": {"count": 100000}}})");
  ASSERT_EQ(t.tasks.size(), 100000u);
  EXPECT_EQ(t.beds().size(), 100000u);
  const auto index = t.id_index();
  EXPECT_EQ(index.size(), t.tasks.size());
  EXPECT_EQ(index.at(t.tasks[77777].id), 77777u);
  EXPECT_EQ(count_tasks(SweepSpec::parse(
                R"({"grid": {"R": [7, 8], "Lstar": [0.43], "mu": [0, 1], "seeds": [1, 2, 3]},
                    "tasks": [{"R": 7, "A": 1}]})")),
            13u);
}

}  // namespace
}  // namespace rodperc

TEST(SweepTasks, ExplicitTaskRunOverrideChangesOnlyThatTask) {
  const rodperc::SweepSpec s = rodperc::SweepSpec::parse(R"({
    "run": {"n_rods": 10, "t_end_T": 2},
    "tasks": [{"R": 7, "Lstar": 0.43, "seed": 1},
              {"R": 7, "Lstar": 0.43, "seed": 1, "run": {"dt_fraction": 30}}]
  })");
  const rodperc::TaskTable t = rodperc::expand(s);
  ASSERT_EQ(t.tasks.size(), 2u);
  EXPECT_EQ(t.tasks[0].input.run.dt_fraction, 0.02);
  EXPECT_EQ(t.tasks[1].input.run.dt_fraction, 30.0);
  EXPECT_EQ(t.tasks[1].input.run.n_rods, 10);
  EXPECT_NE(t.tasks[0].id, t.tasks[1].id);
  // Canonical JSON keeps the override (round trip).
  EXPECT_EQ(rodperc::SweepSpec::from_json(s.to_json()).to_json(), s.to_json());
  try {
    rodperc::SweepSpec::parse(
        R"({"tasks": [{"R": 7, "Lstar": 0.43, "run": {"dt_fraction": -1}}]})");
    ADD_FAILURE() << "accepted a negative dt_fraction";
  } catch (const rodperc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tasks/0/run/dt_fraction"), std::string::npos)
        << e.what();
  }
}

// Friction: mu is a run key, for the whole sweep or per explicit task, and part of the
// task id.
TEST(SweepTasks, FrictionIsARunKeyOfTheSweepAndOfExplicitTasks) {
  const rodperc::TaskTable t =
      rodperc::table_of(R"({"run": {"mu": 0.3}, "grid": {"R": [7], "Lstar": [0.43]},
      "tasks": [{"R": 7, "Lstar": 0.43, "run": {"mu": 0.5, "kt_ratio": 0.4}}]})");
  ASSERT_EQ(t.tasks.size(), 2u);
  EXPECT_EQ(t.tasks[0].input.run.mu, 0.3);
  EXPECT_EQ(t.tasks[0].input.run.kt_ratio, 2.0 / 7.0);
  EXPECT_EQ(t.tasks[1].input.run.mu, 0.5);
  EXPECT_EQ(t.tasks[1].input.run.kt_ratio, 0.4);
  EXPECT_NE(t.tasks[0].id, t.tasks[1].id);
}

TEST(SweepTasks, MuIsAGridAxisBetweenNAndSeed) {
  const rodperc::TaskTable t = rodperc::table_of(
      R"({"run": {"mu": 0.7}, "grid": [{"R": [7], "Lstar": [0.43, 1.0], "mu": [0, 0.3],
      "seeds": [1, 2]}, {"R": [7], "Lstar": [0.43]}]})");
  ASSERT_EQ(t.tasks.size(), 2u * 2u * 2u + 1u);
  int k = 0;
  for (double L : {0.43, 1.0})
    for (double mu : {0.0, 0.3})
      for (std::uint64_t seed : {1u, 2u}) {
        const rodperc::Task& task = t.tasks[static_cast<std::size_t>(k++)];
        EXPECT_EQ(task.Lstar, L);
        EXPECT_EQ(task.input.run.mu, mu);
        EXPECT_EQ(task.input.seed, seed);
      }
  EXPECT_EQ(t.tasks.back().input.run.mu, 0.7);  // no axis: the run's mu
  // The same task with mu from the axis or from the run key is the same task (same id).
  const rodperc::TaskTable a =
      rodperc::table_of(R"({"grid": {"R": [7], "Lstar": [0.43], "mu": 0.3}})");
  const rodperc::TaskTable b =
      rodperc::table_of(R"({"run": {"mu": 0.3}, "grid": {"R": [7], "Lstar": [0.43]}})");
  EXPECT_EQ(a.tasks.at(0).id, b.tasks.at(0).id);
  // Refusals name the path; the canonical form keeps the axis and round-trips.
  EXPECT_NE(rodperc::refusal(R"({"grid": {"R": [7], "Lstar": [0.43], "mu": [0.1, -1]}})")
                .find("/grid/mu/1"),
            std::string::npos);
  EXPECT_NE(rodperc::refusal(R"({"grid": {"R": [7], "Lstar": [0.43], "mu": [0.1, 0.1]}})")
                .find("appears twice"),
            std::string::npos);
  const rodperc::SweepSpec s =
      rodperc::SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [0.43], "mu": [0, 0.5]}})");
  EXPECT_EQ(s.to_json()["grid"]["mu"], nlohmann::json({0.0, 0.5}));
  EXPECT_EQ(rodperc::SweepSpec::from_json(s.to_json()).to_json(), s.to_json());
  EXPECT_FALSE(rodperc::SweepSpec::parse(R"({"grid": {"R": [7], "Lstar": [0.43]}})")
                   .to_json()["grid"]
                   .contains("mu"));
}
