#pragma once
// The master's dispatch: which unit of a campaign's plan goes to which worker next, and what
// each report finishes (a task, a block, the queueing of a combine or of a failed task's whole
// run). The same rules for the serial loop of a one-rank campaign.
#include <cstdint>
#include <set>
#include <vector>

#include "campaign/options.hpp"
#include "campaign/progress.hpp"
#include "campaign/protocol.hpp"
#include "campaign/work_plan.hpp"
#include "campaign/work_unit.hpp"

namespace rodperc::campaign {

struct Dispatcher {
  Plan& plan;
  Progress& progress;
  Outcome& out;
  // Units still to hand out, stored smallest first so that the head of the queue (the largest)
  // is at the back: taking it, or a unit a few places behind it, is O(1) instead of moving the
  // whole queue (16 us per assignment at 10^5 pending rows; bench/master_ceiling.sh).
  std::vector<WorkUnit> pending;
  // Handed out first: combines of tasks whose blocks are all stored, and the whole run of a
  // task one of whose blocks failed (once none of its blocks is in flight).
  std::vector<WorkUnit> urgent;
  std::vector<std::set<int>> beds_of_worker;
  std::vector<char> bed_claimed;
  std::vector<int> blocks_left;  // by row
  std::vector<char> started, finished;
  // 1: a block failed, the task runs whole once in_flight is 0; 2: that whole run is queued.
  std::vector<char> failing;
  std::vector<int> in_flight;                         // blocks handed out and not reported, by row
  std::vector<std::int64_t> trapped;                  // by row, summed over its blocks
  std::vector<std::int64_t> wall_us;                  // by row, summed over its blocks
  std::vector<std::int64_t> dem_lanes;                // by row, the most over its blocks
  std::vector<std::int64_t> units_of_worker;          // assignments per worker (not kStop)
  std::int64_t blocks = 0, combined = 0, wholes = 0;  // units handed out, by kind

  Dispatcher(Plan& p, int ranks, Progress& pr, Outcome& o);
  // A task finished, or one of whose blocks failed: its pending units are skipped.
  bool dropped(int row) const;
  // Urgent units first (combines are cheap and finish tasks); then largest-first, but a unit
  // whose bed the worker already holds is preferred when it costs at least half as much as the
  // head of the queue (a bed costs seconds to build). The blocks still pending of a task one
  // of whose blocks failed are dropped.
  Assignment next(int worker);
  // A unit's report: a task finishes with its whole run or its combine; its last block queues
  // the combine. A failed block stores nothing: once no other block of its task is in flight
  // (none may write after the failure is recorded), the task runs whole, which records the
  // failure exactly as the unsplit run does.
  void report(const Report& rep);
  int unfinished() const;  // tasks of the plan not finished
  bool empty();            // nothing left to hand out
};

}  // namespace rodperc::campaign
