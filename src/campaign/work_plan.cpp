#include "campaign/work_plan.hpp"

#include <algorithm>

#include "campaign/existing_store.hpp"
#include "core/error.hpp"

namespace rodperc::campaign {

namespace {

constexpr int kAutoBlocksPerWorker = 3;
constexpr int kMinAutoRodsPerBlock = 4;

}  // namespace

int rods_per_block_of(int n_rods, int explicit_rpb, int workers, int tasks_to_run) {
  if (explicit_rpb > 0) return explicit_rpb < n_rods ? explicit_rpb : 0;
  if (workers <= tasks_to_run || tasks_to_run == 0) return 0;
  const int blocks = (kAutoBlocksPerWorker * workers + tasks_to_run - 1) / tasks_to_run;
  const int rpb = std::max(kMinAutoRodsPerBlock, (n_rods + blocks - 1) / blocks);
  return rpb < n_rods ? rpb : 0;
}

Plan make_plan(store::StoreWriter& w, const TaskTable& table, bool retry_failed, int workers,
               int rods_per_block) {
  Plan p;
  const auto& info = w.info();
  p.cost.assign(info.tasks.size(), 0);
  p.bed_of_row.assign(info.tasks.size(), 0);
  p.blocks_of_row.assign(info.tasks.size(), 0);
  for (std::size_t i = 0; i < info.tasks.size(); ++i) p.bed_of_row[i] = info.tasks[i].bed_index;
  for (std::size_t b = 0; b < info.beds.size(); ++b)
    p.bed_written.push_back(w.verify_bed(static_cast<int>(b)).state == store::TaskState::Done);
  std::vector<std::vector<char>> rods_done;
  const auto rows = rows_by_id(info);
  for (int pos : table.dispatch_order()) {
    const Task& t = table.tasks[static_cast<std::size_t>(pos)];
    const auto found = rows.find(t.id);
    if (found == rows.end())
      throw RuntimeFailure("store " + info.path + " has no row for task " + t.id);
    const int row = found->second;
    p.cost[static_cast<std::size_t>(row)] = t.est_rod_steps;
    ++p.total;
    p.total_cost += t.est_rod_steps;
    const store::TaskStatus st = w.verify_task(row);
    if (st.state == store::TaskState::Done) {
      ++p.done;
      p.done_cost += t.est_rod_steps;
    } else if (st.state == store::TaskState::Failed && !retry_failed) {
      ++p.failed;
      p.done_cost += t.est_rod_steps;
    } else {
      p.rows.push_back(row);
      // A failed task reruns from scratch; any other keeps the rods it has stored.
      rods_done.push_back(st.state == store::TaskState::Failed
                              ? std::vector<char>(static_cast<std::size_t>(t.input.run.n_rods), 0)
                              : w.verify_rods(row));
    }
  }
  const int to_run = static_cast<int>(p.rows.size());
  for (std::size_t k = 0; k < p.rows.size(); ++k) {
    const int row = p.rows[k];
    const std::vector<char>& ok = rods_done[k];
    const int n = static_cast<int>(ok.size());
    const std::int64_t cost = p.cost[static_cast<std::size_t>(row)];
    const auto stored = static_cast<int>(std::count(ok.begin(), ok.end(), 1));
    p.rods_done_before += stored;
    int rpb = rods_per_block_of(n, rods_per_block, workers, to_run);
    if (stored == n) {  // every block stored, the task not yet combined
      p.units.push_back({row, Unit::Combine, 0, n, 0});
      continue;
    }
    if (rpb == 0 && stored == 0) {
      p.units.push_back({row, Unit::Whole, 0, n, cost});
      continue;
    }
    if (rpb == 0) rpb = n;  // some rods stored: the rest in blocks, then the combine
    ++p.split_tasks;
    // Blocks on the grid of rpb rods, each cut to its rods not yet stored.
    for (int b0 = 0; b0 < n; b0 += rpb) {
      const int b1 = std::min(n, b0 + rpb);
      for (int i = b0; i < b1;) {
        if (ok[static_cast<std::size_t>(i)]) {
          ++i;
          continue;
        }
        int j = i;
        while (j < b1 && !ok[static_cast<std::size_t>(j)]) ++j;
        p.units.push_back({row, Unit::Block, i, j, cost * (j - i) / std::max(n, 1)});
        ++p.blocks_of_row[static_cast<std::size_t>(row)];
        i = j;
      }
    }
  }
  // Largest first at unit granularity (stable: equal costs keep the table's order).
  std::stable_sort(p.units.begin(), p.units.end(),
                   [](const WorkUnit& a, const WorkUnit& b) { return a.cost > b.cost; });
  return p;
}

}  // namespace rodperc::campaign
