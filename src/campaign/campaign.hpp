#pragma once
// A campaign: every task of a task table run on MPI into one store (ARCHITECTURE.md, "The store and
// the campaign").
//
// Rank 0 is the master: it checks or creates the store, hands out tasks on demand (largest
// estimated cost first, preferring tasks whose bed the worker already holds), never spins
// while it waits, and reports progress. Ranks 1.. are workers: each builds the beds it needs
// (deterministic, so every replica is identical), runs the task, and writes the result into
// the store itself (independent parallel-HDF5 writes into space allocated at creation). With
// one rank, that rank does everything in order. A task may be handed out in blocks of rods
// (run.rods_per_block, or automatically when workers outnumber tasks) and is then finished by
// a combine; its stored bytes are those of the unsplit task (docs/store_layout.md).
//
// Resume is the same call on an existing store: finished tasks (verified by checksum) are
// kept, and so are the stored rods of unfinished ones (per-rod checksums); everything else
// runs. Nothing finished is lost, recomputed or duplicated.
#include <mpi.h>

#include <atomic>
#include <string>

#include "campaign/agreement.hpp"
#include "campaign/resources.hpp"
#include "core/error.hpp"
#include "store/store.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

struct Options {
  std::string store_path;
  bool must_exist = false;    // --resume: refuse to create
  bool retry_failed = false;  // also rerun tasks recorded as failed
  bool allow_code_version_change = false;
  double progress_interval_s = 60;  // non-terminal progress lines
  bool progress_tty = false;
  bool quiet = false;
  std::string manifest_text;  // stored as /meta/manifest when the store is created
};

struct Outcome {
  int total = 0;  // tasks in the store selected for this run
  int done = 0;   // done after the run (including earlier runs)
  int failed = 0;
  int pending = 0;  // still unfinished (interrupted)
  int ran = 0;      // tasks computed by this run
};

// Set by SIGUSR1/SIGUSR2/SIGTERM handlers: the master stops handing out tasks, lets running ones
// finish, and the run returns with pending > 0.
extern std::atomic<bool> g_stop_requested;
void install_stop_handlers();

// InputError when a worker's largest task does not fit this node's memory (workers_here
// workers share it); RuntimeFailure when a new store does not fit the free disk at
// store_path. The same check as `rodperc plan --store`.
void check_resources(const SweepSpec& spec, const TaskTable& table, const std::string& manifest,
                     const std::string& store_path, int workers_here, bool store_exists,
                     const std::string& who = "sweep");
// The same check from resources already estimated (estimate_resources(layout_of(...))) for a
// table of n_tasks tasks.
void check_resources(const Resources& r, std::size_t n_tasks, const std::string& store_path,
                     int workers_here, bool store_exists, const std::string& who);

// Collective over `comm`. `rows_selected`: only these task ids run (empty: all of `table`).
// Bad input (a store of another sweep or version, a foreign file, more ranks than rods + 1)
// throws InputError on every rank before anything is written. Rank 0 holds the store's lock
// (store_lock.hpp) from before the store is checked until it is closed: a second writer gets
// AgreedFailure naming the holder. A disk too small for the store fails before creation (or
// when its space is reserved); a store write error on any rank stops the campaign like a stop
// signal (running tasks finish, nothing is recorded as failed) and then throws AgreedFailure.
Outcome run_campaign(const SweepSpec& spec, const TaskTable& table, const Options& opt,
                     MPI_Comm comm);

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
