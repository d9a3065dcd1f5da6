#include "campaign/task_runner.hpp"

#include <cmath>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "campaign/execute_task.hpp"
#include "core/error.hpp"

namespace rodperc::campaign {

TaskRunner::TaskRunner(store::StoreWriter& w, const TaskTable& table, int rank)
    : w_(w), rank_(rank) {
  for (const Task& t : table.tasks) by_id_[t.id] = &t;
}

Report TaskRunner::run(const Assignment& a) {
  const int row = static_cast<int>(a.row);
  const store::TaskLayout& lay = w_.info().tasks[static_cast<std::size_t>(row)];
  const Task& task = *by_id_.at(lay.id);
  Report rep;
  rep.row = row;
  rep.unit = a.unit;
  rep.rod_begin = a.rod_begin;
  Execution ex;
  if (static_cast<Unit>(a.unit) == Unit::Combine) {
    ex = combine_task(w_, row, rank_, 1e-6 * static_cast<double>(a.wall_us),
                      static_cast<std::int32_t>(a.dem_lanes));
  } else {
    const Bed& bed = bed_for(lay.bed_index, task);
    if (a.write_bed) w_.write_bed(lay.bed_index, bed, compute_bed_stats(bed));
    if (static_cast<Unit>(a.unit) == Unit::Block)
      ex = execute_block(w_, row, bed, task.input, static_cast<int>(a.rod_begin),
                         static_cast<int>(a.rod_end), rank_);
    else
      ex = execute_task(w_, row, bed, task.input, rank_);
  }
  rep.kind = static_cast<std::int64_t>(ex.done ? ReportKind::Done : ReportKind::Failed);
  if (ex.done) rep.trapped = ex.result.trapped_count();
  rep.rods = static_cast<std::int64_t>(ex.result.rods.size());
  rep.wall_us = std::llround(1e6 * ex.result.wall_s);
  rep.dem_lanes = ex.result.dem_lanes;
  return rep;
}

const Bed& TaskRunner::bed_for(int index, const Task& task) {
  auto it = beds_.find(index);
  if (it != beds_.end()) return it->second;
  Bed bed = build_bed(task.bed.protocol, task.input.material);
  const std::string& want = w_.info().beds[static_cast<std::size_t>(index)].id;
  if (bed.id != want)
    throw RuntimeFailure("bed built for " + want + " has id " + bed.id +
                         " (code version mismatch?)");
  held_.insert(index);
  return beds_.emplace(index, std::move(bed)).first->second;
}

}  // namespace rodperc::campaign
