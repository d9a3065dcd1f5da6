#include "campaign/campaign.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "campaign/check_resources.hpp"
#include "campaign/dispatch_stats.hpp"
#include "campaign/existing_store.hpp"
#include "campaign/layout_of.hpp"
#include "campaign/loops.hpp"
#include "campaign/polling.hpp"
#include "campaign/progress.hpp"
#include "campaign/task_runner.hpp"
#include "campaign/work_plan.hpp"
#include "store/space.hpp"
#include "store/store_lock.hpp"

namespace rodperc::campaign {

Outcome run_campaign(const SweepSpec& spec, const TaskTable& table, const Options& opt,
                     MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const std::string& path = opt.store_path;
  int exists = 0;
  int local_ranks = 1;  // ranks on rank 0's node share its memory
  {
    MPI_Comm node;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &local_ranks);
    MPI_Comm_free(&node);
  }
  // Rank 0 holds the store's lock until the store is closed (released on return or when the
  // process dies).
  store::StoreLock lock;
  on_root_agreed(comm, [&] {
    if (table.tasks.empty()) throw InputError("the sweep has no tasks");
    // More workers than tasks is fine (tasks are split into blocks of rods), more than rods
    // is not: a worker would never get any.
    std::int64_t rods = 0;
    for (const Task& t : table.tasks) rods += t.input.run.n_rods;
    if (size > 1 && size - 1 > rods)
      throw InputError(std::to_string(size) + " ranks for " + std::to_string(rods) +
                       " rods: use at most " + std::to_string(rods + 1) +
                       " ranks (one master + at most one worker per rod)");
    exists = std::filesystem::exists(path) ? 1 : 0;
    if (!exists && opt.must_exist) throw InputError("--resume " + path + ": no such store");
    if (std::filesystem::is_directory(path))
      throw InputError("--store " + path + " is a directory");
    if (!exists) {
      const auto parent = std::filesystem::absolute(path).parent_path();
      if (!std::filesystem::is_directory(parent))
        throw InputError("--store " + path + ": directory " + parent.string() + " does not exist");
    }
    lock = store::StoreLock::acquire(path, "sweep");
    // The lock is ours: the store may have appeared or gone since the first look.
    exists = std::filesystem::exists(path) ? 1 : 0;
    if (exists) {
      check_existing_store(path, spec, table, opt.allow_code_version_change);
    }
    check_resources(spec, table, opt.manifest_text, path,
                    size > 1 ? std::max(local_ranks - 1, 1) : 1, exists != 0);
  });
  MPI_Bcast(&exists, 1, MPI_INT, 0, comm);

  std::unique_ptr<store::StoreWriter> w;
  if (!exists) {
    // Created under a temporary name and renamed once complete, so the store at `path` always
    // has its whole layout: a kill during creation leaves only the temporary file. Its blocks
    // are reserved before the rename: a store at `path` never runs out of disk.
    const std::string tmp = path + ".creating";
    std::string err;
    try {
      store::StoreWriter c =
          store::StoreWriter::create(tmp, layout_of(spec, table, opt.manifest_text), comm);
      c.close();
    } catch (const std::exception& e) {
      err = e.what();
    }
    agree_on_failure(comm, err);
    on_root_agreed(comm, [&] {
      try {
        store::reserve_file(tmp, std::filesystem::file_size(tmp), "store " + path);
      } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
      }
      std::filesystem::rename(tmp, path);
      lock.attach(path);  // the new store's inode: a hard link to it meets this lock too
    });
    MPI_Barrier(comm);
  }
  {
    std::string err;
    try {
      w = std::make_unique<store::StoreWriter>(store::StoreWriter::open(path, comm));
    } catch (const std::exception& e) {
      err = e.what();
    }
    agree_on_failure(comm, err);
  }

  Plan plan;
  Outcome out;
  std::unique_ptr<Progress> progress;
  {
    // Rank 0 verifies every row; a read error there must reach every rank (not an abort).
    std::string err;
    if (rank == 0) {
      try {
        plan = make_plan(*w, table, opt.retry_failed, size > 1 ? size - 1 : 1, spec.rods_per_block);
      } catch (const std::exception& e) {
        err = std::string("store ") + path + ": " + e.what();
      }
    }
    agree_on_failure(comm, err);
  }
  if (rank == 0) {
    out.total = plan.total;
    out.done = plan.done;
    out.failed = plan.failed;
    progress =
        std::make_unique<Progress>(plan.total, plan.total_cost, plan.done + plan.failed,
                                   plan.done_cost, opt.quiet ? 1e300 : opt.progress_interval_s,
                                   opt.progress_tty && !opt.quiet);  // --quiet: no progress lines
    if (!opt.quiet)
      std::fprintf(stderr, "rodperc sweep: %s: %d tasks, %d done, %d failed, %zu to run on %d %s\n",
                   path.c_str(), plan.total, plan.done, plan.failed, plan.rows.size(),
                   size > 1 ? size - 1 : 1, size > 1 ? "workers" : "rank");
    if (!opt.quiet && plan.split_tasks > 0)
      std::fprintf(stderr,
                   "rodperc sweep: %d tasks in blocks of rods (%zu units; %d rods stored before)\n",
                   plan.split_tasks, plan.units.size(), plan.rods_done_before);
  }
  TaskRunner runner(*w, table, rank);
  std::string failure;  // this rank's store failure
  DispatchStats ds;
  if (size == 1) {
    failure = serial_loop(runner, plan, *progress, out);
  } else if (rank == 0) {
    master_loop(comm, size, plan, *progress, out, ds);
  } else {
    failure = worker_loop(comm, runner);
  }
  barrier_sleeping(comm);  // workers done early wait here without spinning
  try {
    w->close();
  } catch (const std::exception& e) {
    if (failure.empty()) failure = e.what();
  }
  w.reset();
  if (rank == 0 && !opt.quiet) {
    progress->final_line();
    print_dispatch_stats(ds);
  }
  agree_on_failure(
      comm, failure.empty()
                ? failure
                : "store " + path + ": " + failure +
                      "; the sweep stopped (finished tasks are kept: fix the cause, then resume)");
  std::int64_t o[5] = {out.total, out.done, out.failed, out.pending, out.ran};
  MPI_Bcast(o, 5, MPI_INT64_T, 0, comm);
  return {static_cast<int>(o[0]), static_cast<int>(o[1]), static_cast<int>(o[2]),
          static_cast<int>(o[3]), static_cast<int>(o[4])};
}

}  // namespace rodperc::campaign
