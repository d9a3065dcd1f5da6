#pragma once
// A task table as a store layout: the one way tasks become a store (a campaign's, the single
// task of `rodperc run`, and the sizes `rodperc plan` reports).
#include <string>
#include <vector>

#include "core/units.hpp"
#include "store/layout.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

// The store layout of tasks and their beds, the one way a task table becomes a store (a
// campaign's, and the single task of `rodperc run`): the beds in order, each task in order
// pointing at its bed by Task::bed.id (InputError when that bed is not among `beds`).
store::StoreLayoutSpec layout_of_tasks(const std::string& kind, const Material& material,
                                       const std::vector<Task>& tasks,
                                       std::vector<store::BedSlot> beds);

// The store layout a campaign of `table` creates (tasks, beds, the sweep and manifest text).
store::StoreLayoutSpec layout_of(const SweepSpec& spec, const TaskTable& table,
                                 const std::string& manifest = "");

}  // namespace rodperc::campaign
