#pragma once
// Master/worker messages: fixed arrays of int64, one message each way per unit of work.
//   worker -> master (kTagReport): {kind, row, trapped rods, rods, unit, rod_begin, wall_us,
//                                   dem_lanes}
//   master -> worker (kTagAssign): {row or kStop, write_bed flag, unit, rod_begin, rod_end,
//                                   wall_us, dem_lanes}
// A unit is a whole task, a block of its rods, or the combine of a task whose blocks are all
// stored (docs/store_layout.md, "Tasks in blocks"). The master never touches physics or the
// store's data; workers never talk to each other.
#include <cstdint>

namespace rodperc::campaign {

constexpr int kTagReport = 101;
constexpr int kTagAssign = 102;
constexpr std::int64_t kStop = -1;

// StoreFailed: writing the row failed (the store's failure, not the task's): the master stops
// handing out tasks; the row stays pending.
enum class ReportKind : std::int64_t { Ready = 0, Done = 1, Failed = 2, StoreFailed = 3 };

// Whole: run_task over every rod, write_task. Block: rods [rod_begin, rod_end), write_rods (a
// block that fails stores nothing; the master then has its task run Whole, so the failure
// recorded is the unsplit one). Combine: read the task's rods back, sum them in rod order,
// write the task's rows and record.
enum class Unit : std::int64_t { Whole = 0, Block = 1, Combine = 2 };

struct Report {
  std::int64_t kind = 0, row = -1, trapped = 0, rods = 0;
  std::int64_t unit = 0, rod_begin = 0;  // the unit done
  std::int64_t wall_us = 0;              // the unit's run time [us]
  std::int64_t dem_lanes = 0;            // lanes of the DEM path that ran it (0: scalar)
};

struct Assignment {
  std::int64_t row = kStop;
  std::int64_t write_bed = 0;  // 1: this worker also writes the task's bed into the store
  std::int64_t unit = 0;       // Unit
  std::int64_t rod_begin = 0, rod_end = 0;
  std::int64_t wall_us = 0;    // Combine: the task's blocks' run time in this campaign [us]
  std::int64_t dem_lanes = 0;  // Combine: the most lanes of its blocks in this campaign
};

constexpr int kReportInts = 8;
constexpr int kAssignInts = 7;
static_assert(sizeof(Report) == kReportInts * sizeof(std::int64_t));
static_assert(sizeof(Assignment) == kAssignInts * sizeof(std::int64_t));

}  // namespace rodperc::campaign
