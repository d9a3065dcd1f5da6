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

#include "campaign/agreement.hpp"
#include "campaign/check_resources.hpp"
#include "campaign/layout_of.hpp"
#include "campaign/options.hpp"
#include "campaign/stop_signal.hpp"
#include "core/error.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

// Collective over `comm`. `rows_selected`: only these task ids run (empty: all of `table`).
// Bad input (a store of another sweep or version, a foreign file, more ranks than rods + 1)
// throws InputError on every rank before anything is written. Rank 0 holds the store's lock
// (store_lock.hpp) from before the store is checked until it is closed: a second writer gets
// AgreedFailure naming the holder. A disk too small for the store fails before creation (or
// when its space is reserved); a store write error on any rank stops the campaign like a stop
// signal (running tasks finish, nothing is recorded as failed) and then throws AgreedFailure.
Outcome run_campaign(const SweepSpec& spec, const TaskTable& table, const Options& opt,
                     MPI_Comm comm);

}  // namespace rodperc::campaign
