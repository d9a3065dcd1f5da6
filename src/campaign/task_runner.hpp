#pragma once
// A worker's side of a campaign: the units it is handed, run into the store.
#include <map>
#include <set>
#include <string>

#include "bed/bed.hpp"
#include "campaign/protocol.hpp"
#include "store/store.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

// The worker's side of one unit: bed (built once per worker), run, write.
class TaskRunner {
 public:
  TaskRunner(store::StoreWriter& w, const TaskTable& table, int rank);
  // Runs the unit `a` (its bed built the first time it is needed, and written when `a` says
  // so); returns the report for the master. A store write error propagates.
  Report run(const Assignment& a);
  const std::set<int>& beds_held() const { return held_; }

 private:
  const Bed& bed_for(int index, const Task& task);

  store::StoreWriter& w_;
  int rank_;
  std::map<std::string, const Task*> by_id_;
  std::map<int, Bed> beds_;
  std::set<int> held_;
};

}  // namespace rodperc::campaign
