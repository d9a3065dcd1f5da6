#include "campaign/loops.hpp"

#include <algorithm>
#include <chrono>
#include <exception>

#include "campaign/dispatcher.hpp"
#include "campaign/polling.hpp"
#include "campaign/protocol.hpp"
#include "campaign/stop_signal.hpp"

namespace rodperc::campaign {

void master_loop(MPI_Comm comm, int size, Plan& plan, Progress& progress, Outcome& out,
                 DispatchStats& ds) {
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  Dispatcher d(plan, size, progress, out);
  const std::int64_t half = static_cast<std::int64_t>(plan.units.size() / 2);
  auto wh = w0;
  double ch = c0;
  int active = size - 1;
  bool store_failed = false;  // a worker could not write: stop as on a stop signal
  while (active > 0) {
    Report rep;
    MPI_Request req;
    MPI_Status st;
    MPI_Irecv(&rep, kReportInts, MPI_INT64_T, MPI_ANY_SOURCE, kTagReport, comm, &req);
    wait_sleeping(&req, &st, [&] { progress.tick(); });
    const int worker = st.MPI_SOURCE;
    const auto kind = static_cast<ReportKind>(rep.kind);
    if (kind == ReportKind::StoreFailed) {
      store_failed = true;
    } else if (kind != ReportKind::Ready) {
      d.report(rep);
    }
    Assignment a = g_stop_requested.load() || store_failed ? Assignment{} : d.next(worker);
    if (a.row == kStop) {
      --active;
    } else {
      if (++ds.assignments == half) {
        wh = std::chrono::steady_clock::now();
        ch = process_cpu_s();
      }
    }
    MPI_Send(&a, kAssignInts, MPI_INT64_T, worker, kTagAssign, comm);
    ds.messages += 2;
    progress.tick();
  }
  out.pending = d.unfinished();
  ds.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  ds.cpu_s = process_cpu_s() - c0;
  if (half > 0 && ds.assignments >= half) {
    ds.half_assignments = ds.assignments - half;
    ds.half_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wh).count();
    ds.half_cpu_s = process_cpu_s() - ch;
  }
  ds.wholes = d.wholes;
  ds.blocks = d.blocks;
  ds.combines = d.combined;
  ds.workers = size - 1;
  ds.min_units = ds.max_units = d.units_of_worker.size() > 1 ? d.units_of_worker[1] : 0;
  for (std::size_t k = 1; k < d.units_of_worker.size(); ++k) {
    ds.busy_workers += d.units_of_worker[k] > 0 ? 1 : 0;
    ds.min_units = std::min(ds.min_units, d.units_of_worker[k]);
    ds.max_units = std::max(ds.max_units, d.units_of_worker[k]);
  }
}

std::string worker_loop(MPI_Comm comm, TaskRunner& runner) {
  Report rep;  // Ready
  std::string failure;
  for (;;) {
    MPI_Send(&rep, kReportInts, MPI_INT64_T, 0, kTagReport, comm);
    Assignment a;
    MPI_Request req;
    MPI_Irecv(&a, kAssignInts, MPI_INT64_T, 0, kTagAssign, comm, &req);
    wait_sleeping(&req, MPI_STATUS_IGNORE);
    if (a.row == kStop) return failure;
    try {
      rep = runner.run(a);
    } catch (const std::exception& e) {
      // The store (or the bed) could not be written: tell the master, which sends kStop.
      failure = e.what();
      rep = Report{};
      rep.kind = static_cast<std::int64_t>(ReportKind::StoreFailed);
      rep.row = a.row;
    }
  }
}

std::string serial_loop(TaskRunner& runner, Plan& plan, Progress& progress, Outcome& out) {
  Dispatcher d(plan, 1, progress, out);
  std::string failure;
  while (!d.empty() && !g_stop_requested.load()) {
    const Assignment a = d.next(0);
    try {
      d.report(runner.run(a));
    } catch (const std::exception& e) {
      failure = e.what();
      break;
    }
    progress.tick();
  }
  out.pending = d.unfinished();
  return failure;
}

}  // namespace rodperc::campaign
