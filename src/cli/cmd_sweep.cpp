// rodperc sweep: a whole campaign on MPI into one store; the same command resumes.
#include <mpi.h>
#include <unistd.h>

#include <cstdio>

#include "app/campaign_input.hpp"
#include "campaign/agreement.hpp"
#include "campaign/campaign.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/dem_path_option.hpp"
#include "cli/mpi_session.hpp"
#include "core/error.hpp"

namespace rodperc::cli {

namespace {

constexpr int kExitInterrupted = 3;
constexpr int kExitSomeFailed = 4;

int run(const std::vector<std::string>& argv, int rank) {
  Args a("sweep",
         "mpirun -n P rodperc sweep SWEEP --store FILE [options]\n"
         "       mpirun -n P rodperc sweep --resume FILE [options]\n"
         "       mpirun -n P rodperc sweep --manifest MANIFEST --store FILE [options]",
         "Runs every task of a sweep (or of a manifest) into one parallel HDF5 store. Rank 0 is\n"
         "the master (it hands out tasks, largest first, and prints progress to stderr); the\n"
         "other ranks build the beds they need, run tasks and write their results themselves.\n"
         "With one rank, that rank does everything. On an existing store the same command\n"
         "resumes: verified finished tasks are kept, everything else runs.\n"
         "Clean stop (no new task starts, running ones finish, exit 3): SIGUSR1 or SIGUSR2 to\n"
         "mpirun (it forwards them to every rank), or SIGTERM/SIGUSR1 to every rank (srun,\n"
         "scancel --signal=TERM). SIGTERM or Ctrl-C to mpirun is NOT a clean stop: Open MPI kills\n"
         "the ranks after 1 s; finished tasks are kept, the ones in flight rerun on resume.\n"
         "One writer per store: a second sweep, resume or index on it is refused (FILE.lock).");
  a.positional("SWEEP", "sweep file (JSON); not with --resume or --manifest", false)
      .option("--store", "FILE", "campaign store (HDF5): created, or resumed when it exists")
      .option("--resume", "FILE", "resume this store with the sweep it records")
      .option("--manifest", "FILE",
              "run exactly the tasks of this manifest (rodperc plan --manifest)")
      .flag("--retry-failed", "also rerun tasks recorded as failed")
      .flag("--allow-version-change", "resume a store written by another rodperc version")
      .option("--progress-interval", "S",
              "seconds between progress lines when stderr is not a terminal", "60")
      .flag("--quiet", "no progress output");
  add_dem_path_option(a).epilog(
      "exit codes: 0 every task done, 2 bad input (nothing changed), 1 runtime failure,\n"
      "3 stopped early (resume to finish), 4 finished but some tasks failed (rodperc status)");
  if (!a.parse(argv)) return 0;
  const int given =
      (a.has("SWEEP") ? 1 : 0) + (a.has("--resume") ? 1 : 0) + (a.has("--manifest") ? 1 : 0);
  if (given != 1) a.fail("give exactly one of SWEEP, --resume FILE or --manifest FILE");
  if (a.has("--resume") && a.has("--store")) a.fail("--resume FILE names the store: drop --store");
  if (!a.has("--resume") && !a.has("--store")) a.fail("--store FILE is required");
  const DemPath dem_path = dem_path_option(a);

  campaign::Options opt;
  opt.store_path = a.has("--resume") ? a.str("--resume") : a.str("--store");
  opt.must_exist = a.has("--resume");
  opt.retry_failed = a.has("--retry-failed");
  opt.allow_code_version_change = a.has("--allow-version-change");
  opt.progress_interval_s = a.number("--progress-interval", 60);
  opt.progress_tty = isatty(fileno(stderr)) != 0;
  opt.quiet = a.has("--quiet");

  // What runs: the sweep or manifest given, or the one the store records on --resume.
  using From = app::CampaignInputRequest::From;
  app::CampaignInputRequest req;
  if (a.has("--resume")) {
    req.from = From::Resume;
    req.path = opt.store_path;
  } else if (a.has("--manifest")) {
    req.from = From::Manifest;
    req.path = a.str("--manifest");
  } else {
    req.from = From::Sweep;
    req.path = a.str("SWEEP");
  }
  req.dem_path = dem_path;
  const app::CampaignInput in = app::read_campaign_input(req, MPI_COMM_WORLD);
  opt.manifest_text = in.manifest_text;
  const campaign::Outcome o = campaign::run_campaign(in.spec, in.table, opt, MPI_COMM_WORLD);
  if (o.pending > 0) {
    if (rank == 0)
      std::fprintf(stderr,
                   "rodperc sweep: stopped with %d tasks unfinished: resume with rodperc sweep "
                   "--resume %s\n",
                   o.pending, opt.store_path.c_str());
    return kExitInterrupted;
  }
  if (o.failed > 0) {
    if (rank == 0)
      std::fprintf(stderr,
                   "rodperc sweep: finished; %d tasks failed (rodperc status %s; rerun with "
                   "--retry-failed)\n",
                   o.failed, opt.store_path.c_str());
    return kExitSomeFailed;
  }
  return 0;
}

}  // namespace

// Installed before MPI starts, so that a stop signal that arrives during start-up (Slurm's
// --signal can come early) is a clean stop, not a kill.
void sweep_signal_handlers() { campaign::install_stop_handlers(); }

int cmd_sweep(const std::vector<std::string>& argv) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  try {
    return run(argv, rank);
  } catch (const InputError&) {
    if (rank != 0) return 2;  // every rank agreed on the error: rank 0 prints it once
    throw;
  } catch (const campaign::AgreedFailure&) {
    if (rank != 0) return 1;  // likewise (a second writer, a full disk, a store write error)
    throw;
  } catch (const std::exception& e) {
    // A failure on one rank leaves the others waiting in a collective: take them all down.
    std::fprintf(stderr, "rodperc: rank %d: %s\n", rank, e.what());
    std::fflush(stderr);
    MpiSession::abort_all(1);
    return 1;
  }
}

}  // namespace rodperc::cli
