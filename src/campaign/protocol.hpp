#pragma once
// Master/worker messages: fixed arrays of int64, one message each way per task.
//   worker -> master (kTagReport): {kind, row, trapped rods, status}
//   master -> worker (kTagAssign): {row or kStop, write_bed flag}
// The master never touches physics or the store's data; workers never talk to each other.
#include <cstdint>

namespace rodperc::campaign {

constexpr int kTagReport = 101;
constexpr int kTagAssign = 102;
constexpr std::int64_t kStop = -1;

// StoreFailed: writing the row failed (the store's failure, not the task's): the master stops
// handing out tasks; the row stays pending.
enum class ReportKind : std::int64_t { Ready = 0, Done = 1, Failed = 2, StoreFailed = 3 };

struct Report {
  std::int64_t kind = 0, row = -1, trapped = 0, rods = 0;
};

struct Assignment {
  std::int64_t row = kStop;
  std::int64_t write_bed = 0;  // 1: this worker also writes the task's bed into the store
};

static_assert(sizeof(Report) == 4 * sizeof(std::int64_t));
static_assert(sizeof(Assignment) == 2 * sizeof(std::int64_t));

}  // namespace rodperc::campaign
