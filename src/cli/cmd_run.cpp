// rodperc run: one task into a single-task store (the 1-task case of the campaign layout).
#include <algorithm>
#include <climits>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "app/run_one_task.hpp"
#include "bed/bed_parameters.hpp"
#include "bed/bed_protocol.hpp"
#include "campaign/execute_task.hpp"
#include "cli/args.hpp"
#include "cli/bed_check_option.hpp"
#include "cli/commands.hpp"
#include "cli/dem_path_option.hpp"
#include "cli/parameter_options.hpp"
#include "cli/progress_report.hpp"
#include "core/error.hpp"
#include "core/material_parameters.hpp"
#include "dem/percolation_run.hpp"
#include "dem/run_parameters.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::cli {

namespace {

// Read with a form of their own: --trace-rods takes "all" (the campaign default is 0, a single
// task is traced by default).
const std::set<std::string> kRunByHand = {"trace_rods"};

Args run_args() {
  Args a("run",
         "rodperc run --R R (--Lstar L | --A A) [--n N|auto] [--seed S] [--rods N] [--t-end T] "
         "[--bed FILE | --n-bed N] --out FILE [options]",
         "Runs one task: N rods of size ratio R and length L* (or aspect ratio A) made of n\n"
         "spheres fall through a frozen bed, and every observable lands in a single-task store\n"
         "(the campaign layout with one task; docs/store_layout.md). Times are in units of\n"
         "T = sqrt(d_L/g), lengths in d_L, velocities in V = sqrt(g d_L). Without --bed the bed\n"
         "of the seed is built with the paper's protocol and stored in the file. The store is\n"
         "written to a temporary file renamed onto --out at the end: nothing is left at --out on\n"
         "failure.");
  a.option("--R", "R", "size ratio d_L / d_S (> 1)")
      .option("--Lstar", "L", "scaled length l / d_L (give --Lstar or --A)")
      .option("--A", "A", "aspect ratio l / d_S, 1 <= A <= n (a sphere: --A 1 --n 1)")
      .option("--n", "N|auto",
              "constituent spheres, 1..64, or auto (1 for A = 1, 5 below A = 5, else 11)", "auto")
      .option("--seed", "S", "seed of the rods' initial conditions and of the default bed", "1")
      .option("--bed", "FILE",
              "bed to use: a bed or store .h5 file, or a text bed (box line, x y z [d])")
      .option("--bed-id", "ID", "which bed of a --bed file holding several (a campaign store)");
  // The run, material and bed parameters: one option per line of their tables, with the
  // tables' names, defaults and ranges (a sweep takes the same values).
  add_parameter_options(a, run_parameters(), kRunByHand);
  a.option("--trace-rods", "N|all",
           "rods (the first N) that also store x, y and the axis per sample, for rodperc export "
           "(20 B per rod and sample; campaigns default to 0)",
           "all");
  add_parameter_options(a, material_parameters());
  add_parameter_options(a, bed_parameters());
  a.option("--out", "FILE", "the store to write (HDF5); an existing file needs --force")
      .flag("--force", "replace an existing --out file (never a campaign store)")
      .flag("--quiet", "no progress or final line")
      .option("--log", "FILE",
              "append the progress lines to FILE with UTC time stamps (also with --quiet)")
      .epilog(
          "exit codes: 0 done, 2 bad input (nothing written), 1 runtime failure (nothing at "
          "--out),\n"
          "4 the task failed numerically (recorded in --out as failed, with its reason and no "
          "data)");
  add_dem_path_option(a);
  add_allow_overlap_option(a);
  return a;
}

// docs/errors.md: the task failed numerically (the same code as a sweep with a failed task).
constexpr int kExitTaskFailed = 4;

}  // namespace

int cmd_run(const std::vector<std::string>& argv) {
  Args a = run_args();
  if (!a.parse(argv)) return 0;

  // 1. Inputs (usage errors, exit 2) before any work.
  TaskInput in;
  read_parameter_options(a, material_parameters(), in.material);
  in.size_ratio = a.number("--R");
  a.require_one_of("--Lstar", "--A");
  if (a.has("--Lstar")) {
    const double Ls = a.number("--Lstar");
    if (!(Ls > 0))
      a.fail("--Lstar = " + a.str("--Lstar") + " is invalid: L* must be > 0 (and >= 1/R)");
    in.A = A_of_Lstar(Ls, in.size_ratio);
  } else {
    in.A = a.number("--A");
  }
  const std::string nstr = a.str("--n", "auto");
  in.n = nstr == "auto" ? kAutoN : static_cast<int>(a.integer("--n", 1, kMaxConstituents));
  in.seed = a.u64("--seed", 1);
  read_parameter_options(a, run_parameters(), in.run, kRunByHand);
  // Traced by default: a single task is what one watches in ParaView. "all" is stored as the
  // rod count, so the task id is the same as with --trace-rods N for N = --rods.
  const std::string trace = a.str("--trace-rods", "all");
  if (trace == "all") {
    in.run.trace_rods = in.run.n_rods;
  } else {
    const Parameter<RunParams>& p = find_parameter(run_parameters(), "trace_rods");
    const auto n = static_cast<double>(a.integer("--trace-rods", INT_MIN, INT_MAX));
    if (!p.range.contains(n))
      a.fail(out_of_range_message("--trace-rods", n, p.name, p.unit, p.range));
    in.run.trace_rods = std::min(in.run.n_rods, static_cast<int>(n));
  }
  in.dem_path = dem_path_option(a);
  a.forbid_together("--bed", "--n-bed");
  if (a.has("--bed-id") && !a.has("--bed")) a.fail("--bed-id needs --bed");
  if (a.has("--allow-overlap") && !a.has("--bed")) a.fail("--allow-overlap needs --bed");
  BedProtocol protocol;
  protocol.seed = in.seed;
  read_parameter_options(a, bed_parameters(), protocol);
  const std::string out = a.str("--out");
  const bool quiet = a.has("--quiet");

  Task task;
  try {
    task_geometry(in);  // run parameters and geometry: InputError naming the value
    task = make_task(in, protocol);
    if (!a.has("--bed")) validate_bed_protocol(task.bed.protocol);
  } catch (const InputError& e) {
    throw InputError("run: " + std::string(e.what()));
  }

  app::RunRequest req;
  req.task = std::move(task);
  req.material = in.material;
  if (a.has("--bed")) {
    req.bed_file = a.str("--bed");
    req.bed_id = a.str("--bed-id", "");
    req.bed_check = bed_check_option(a);
  }
  req.t_end_text = a.str("--t-end", "200");
  req.out = out;
  req.force = a.has("--force");

  // Opened once the run's checks have passed: a refused run leaves no --log behind.
  std::optional<ProgressReport> report;
  app::RunProgress progress;
  progress.begin = [&] { report.emplace("rodperc run", quiet, a.str("--log", "")); };
  progress.line = [&](const std::string& s) { report->line(s); };
  progress.update = [&](const std::string& s) { report->update(s); };
  const app::RunOutcome o = app::run_one_task(req, progress);

  const campaign::Execution& ex = o.execution;
  if (!ex.done) {
    // Recorded in the store (status failed, its reason, no data); the exit code of a sweep
    // with a failed task, so that scripts notice.
    std::fprintf(stderr, "rodperc: run: task %s failed (recorded in %s): %s\n", o.task_id.c_str(),
                 out.c_str(), ex.failure.c_str());
    return kExitTaskFailed;
  }
  const TaskResult& res = ex.result;
  if (!quiet)
    std::printf("rodperc run: wrote %s: task %s, %d rods, %d trapped, %.2f s\n", out.c_str(),
                o.task_id.c_str(), static_cast<int>(res.rods.size()), res.trapped_count(),
                res.wall_s);
  return 0;
}

}  // namespace rodperc::cli
