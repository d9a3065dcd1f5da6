// The limits a store layout is planned within, at their edges: at most 1e8 trajectory samples
// per rod (docs/errors.md), ids of at most kIdWidth bytes (the width of /tasks/id and
// /beds/ids: a longer id would be cut in the file), a task's bed among the store's beds. The
// value at the limit is planned, the next one is refused naming the task.
#include <gtest/gtest.h>

#include <string>

#include "bed/bed_protocol.hpp"
#include "core/error.hpp"
#include "store/layout.hpp"
#include "task_input.hpp"

using namespace rodperc;
using namespace rodperc::store;

namespace {

const Bed& small_bed() {
  static const Bed bed = make_bed_for_seed(1, 100, Material{});
  return bed;
}

StoreLayoutSpec one_task(const TaskInput& in, const std::string& id = "a") {
  StoreLayoutSpec spec;
  spec.beds.push_back(bed_slot(small_bed()));
  TaskSlot s;
  s.id = id;
  s.input = in;
  spec.tasks.push_back(s);
  return spec;
}

std::string refusal(const StoreLayoutSpec& spec) {
  try {
    plan_layout(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StoreBounds, AtMost1e8TrajectorySamplesPerRod) {
  // 2% either side of the limit: the sample interval is a whole number of steps, so the count
  // is t_end / interval to within a step's share of the interval (0.2% here).
  TaskInput in = rodperc::testing::task_input(7, 3.01, 5, 1, 1, 1);
  in.run.sample_dt_T = 0.05;
  in.run.t_end_T = 0.98e8 * 0.05;
  const StoreLayoutSpec inside = one_task(in);
  ASSERT_EQ(refusal(inside), "");
  const StoreInfo info = plan_layout(inside);
  EXPECT_GT(info.tasks[0].n_samples, 97'000'000);
  EXPECT_LE(info.tasks[0].n_samples, 100'000'000);
  in.run.t_end_T = 1.02e8 * 0.05;
  const std::string m = refusal(one_task(in));
  EXPECT_NE(m.find("task 0 (id a)"), std::string::npos) << m;
  EXPECT_NE(m.find("trajectory samples per rod: at most 100000000"), std::string::npos) << m;
}

TEST(StoreBounds, IdsOfAtMostTheirColumnsWidth) {
  const TaskInput in = rodperc::testing::task_input(7, 3.01, 5, 1, 1, 1);
  EXPECT_EQ(refusal(one_task(in, std::string(kIdWidth, 't'))), "");
  EXPECT_NE(refusal(one_task(in, std::string(kIdWidth + 1, 't'))).find("the id must be 1 to"),
            std::string::npos);
  EXPECT_NE(refusal(one_task(in, "")), "");
  StoreLayoutSpec spec = one_task(in);
  spec.beds[0].id = std::string(kIdWidth, 'b');
  EXPECT_EQ(refusal(spec), "");
  spec.beds[0].id = std::string(kIdWidth + 1, 'b');
  EXPECT_NE(refusal(spec).find("must be 1 to"), std::string::npos);
}

TEST(StoreBounds, ATasksBedIsOneOfTheStores) {
  const TaskInput in = rodperc::testing::task_input(7, 3.01, 5, 1, 1, 1);
  StoreLayoutSpec spec = one_task(in);
  spec.beds.push_back(bed_slot(make_bed_for_seed(2, 100, Material{})));
  spec.tasks[0].bed_index = 1;
  EXPECT_EQ(refusal(spec), "");
  spec.tasks[0].bed_index = 2;
  EXPECT_NE(refusal(spec).find("bed_index 2 is outside the store's 2 beds"), std::string::npos);
  spec.tasks[0].bed_index = -1;
  EXPECT_NE(refusal(spec), "");
}

}  // namespace
