// rodperc run: one task into a single-task store (the 1-task case of the campaign layout).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "campaign/campaign.hpp"
#include "campaign/execute_task.hpp"
#include "campaign/resources.hpp"
#include "cli/args.hpp"
#include "cli/bed_check_option.hpp"
#include "cli/commands.hpp"
#include "cli/dem_path_option.hpp"
#include "cli/progress_report.hpp"
#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "store/bed_file.hpp"
#include "store/hdf5_output.hpp"
#include "store/space.hpp"
#include "store/store.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::cli {

namespace {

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
      .option("--rods", "N", "rods in the task", "1000")
      .option("--t-end", "T", "end of the run [T]", "200")
      .option("--sample-dt", "T", "trajectory sample interval [T]", "0.05")
      .flag("--clip-attractive", "clip the spring-dashpot force at zero (default: unclipped)")
      .option("--bed", "FILE",
              "bed to use: a bed or store .h5 file, or a text bed (box line, x y z [d])")
      .option("--bed-id", "ID", "which bed of a --bed file holding several (a campaign store)")
      .option("--n-bed", "N", "spheres of the bed built when --bed is not given", "3000")
      .option("--dt-fraction", "F", "time step as a fraction of the contact time t_c", "0.02")
      .option("--trap-window", "T", "window of the mean |v_z| trap criterion [T]", "1.2")
      .option("--trap-threshold", "V", "|v_z| trap threshold [V]", "2.2e-4")
      .option("--confirm-window", "T", "whole-motion confirmation before freezing a rod [T]", "5")
      .option("--contact-samples", "N", "contact points sampled per rod", "8")
      .option("--trace-rods", "N|all",
              "rods (the first N) that also store x, y and the axis per sample, "
              "for rodperc export (20 B per rod and sample; campaigns default to 0)",
              "all")
      .option("--drop-gap", "D", "initial centre height z = D + l/2 [d_L]", "1")
      .option("--eps-arrest", "D", "arrest: the centre stays within D of its final position [d_L]",
              "0.05")
      .option("--rest-time", "T",
              "caged: not trapped but at rest this long at the end of the run [T]", "10")
      .option("--arrest-resolution", "T",
              "interval of the positions the arrest time is computed from [T], <= 0.01", "0.01")
      .option("--unpause-descent", "D", "unpaused: descent after a rest of --rest-time [d_L]",
              "0.5")
      .option("--mass", "cylinder|spheres",
              "rod mass: uniform cylinder, or n m_S (MercuryDPM's clump tool)", "cylinder")
      .option("--inertia", "cylinder|spheres",
              "rod inertia I_perp: uniform cylinder, or sum of the spheres", "cylinder")
      .option("--mu", "MU",
              "sliding friction coefficient; 0 is the frictionless model (docs/physics.md 3.1)",
              "0")
      .option("--kt-ratio", "K", "tangential stiffness k_t / k_n (with --mu > 0)", "2/7")
      .option("--gammat-ratio", "G", "tangential damping gamma_t / gamma_n (with --mu > 0)", "0.5")
      .option("--k-n", "DYN_CM", "normal spring constant [dyn/cm]", "1e5")
      .option("--gamma-n", "G_S", "normal dashpot [g/s]", "0.47")
      .option("--out", "FILE", "the store to write (HDF5); an existing file needs --force")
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
  in.material.k_n_dyn_cm = a.number("--k-n", in.material.k_n_dyn_cm);
  in.material.gamma_n_g_s = a.number("--gamma-n", in.material.gamma_n_g_s);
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
  in.run.n_rods = static_cast<int>(a.integer("--rods", 1000, 1, 100000000));
  in.run.t_end_T = a.number("--t-end", in.run.t_end_T);
  in.run.sample_dt_T = a.number("--sample-dt", in.run.sample_dt_T);
  in.run.clip_attractive = a.has("--clip-attractive");
  in.run.dt_fraction = a.number("--dt-fraction", in.run.dt_fraction);
  in.run.trap_window_T = a.number("--trap-window", in.run.trap_window_T);
  in.run.trap_threshold_V = a.number("--trap-threshold", in.run.trap_threshold_V);
  in.run.confirm_window_T = a.number("--confirm-window", in.run.confirm_window_T);
  in.run.contact_sample_per_rod = static_cast<int>(a.integer("--contact-samples", 8, 0, 1000));
  // Traced by default: a single task is what one watches in ParaView. "all" is stored as the
  // rod count, so the task id is the same as with --trace-rods N for N = --rods.
  const std::string trace = a.str("--trace-rods", "all");
  in.run.trace_rods =
      trace == "all"
          ? in.run.n_rods
          : std::min(in.run.n_rods, static_cast<int>(a.integer("--trace-rods", 0, 0, 100000000)));
  in.run.drop_gap_d_L = a.number("--drop-gap", in.run.drop_gap_d_L);
  in.run.eps_arrest_d_L = a.number("--eps-arrest", in.run.eps_arrest_d_L);
  in.run.rest_time_T = a.number("--rest-time", in.run.rest_time_T);
  in.run.arrest_resolution_T = a.number("--arrest-resolution", in.run.arrest_resolution_T);
  in.run.unpause_descent_d_L = a.number("--unpause-descent", in.run.unpause_descent_d_L);
  auto model = [&](const char* opt) {
    const std::string v = a.str(opt, "cylinder");
    if (v != "cylinder" && v != "spheres")
      a.fail(std::string(opt) + " = " + v + " is invalid: use cylinder or spheres");
    return v == "spheres";
  };
  in.run.mass_sum_of_spheres = model("--mass");
  in.run.inertia_sum_of_spheres = model("--inertia");
  in.run.mu = a.number("--mu", in.run.mu);
  in.run.kt_ratio = a.number("--kt-ratio", in.run.kt_ratio);
  in.run.gammat_ratio = a.number("--gammat-ratio", in.run.gammat_ratio);
  if (!(in.run.mu >= 0 && in.run.mu <= 100))
    a.fail("--mu = " + a.str("--mu") + " is invalid: need 0 <= mu <= 100");
  if (!(in.run.kt_ratio > 0 && in.run.kt_ratio <= 100))
    a.fail("--kt-ratio = " + a.str("--kt-ratio") + " is invalid: need 0 < k_t/k_n <= 100");
  if (!(in.run.gammat_ratio >= 0 && in.run.gammat_ratio <= 100))
    a.fail("--gammat-ratio = " + a.str("--gammat-ratio") +
           " is invalid: need 0 <= gamma_t/gamma_n <= 100");
  in.dem_path = dem_path_option(a);
  a.forbid_together("--bed", "--n-bed");
  if (a.has("--bed-id") && !a.has("--bed")) a.fail("--bed-id needs --bed");
  if (a.has("--allow-overlap") && !a.has("--bed")) a.fail("--allow-overlap needs --bed");
  BedProtocol protocol;
  protocol.seed = in.seed;
  protocol.n_bed = static_cast<int>(a.integer("--n-bed", 3000, 1, 100000000));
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

  // The bed of --bed first: one that is not a bed is refused before anything is written.
  Bed bed;
  if (a.has("--bed"))
    bed = store::load_bed_file(a.str("--bed"), a.str("--bed-id", ""), bed_check_option(a));

  // What the task will need, before anything is built: memory for its rods and the store's
  // bytes at --out (InputError / RuntimeFailure naming the keys).
  {
    store::BedSlot bs;  // the bed's size before it is loaded: 1 sphere stands for a --bed file
    bs.id = task.bed.id;
    bs.n_spheres = a.has("--bed") ? 1 : protocol.n_bed;
    const store::StoreLayoutSpec est = campaign::layout_of_tasks("task", in.material, {task}, {bs});
    campaign::Resources res;
    try {
      res = campaign::estimate_resources(est);
    } catch (const InputError& e) {
      throw InputError("run: " + std::string(e.what()));
    }
    campaign::require_memory(res.worker_peak_bytes, 1,
                             "run: --rods " + std::to_string(in.run.n_rods) + " with --t-end " +
                                 a.str("--t-end", "200") + " (" +
                                 std::to_string(res.largest_samples) + " samples per rod)",
                             "lower --rods or --t-end, or raise --sample-dt");
    store::require_space(out, res.store.total_bytes, res.store.total_bytes,
                         "run: the store " + out);
  }
  // The output gate: an existing --out only with --force (locked until replaced), never a
  // campaign store nor the --bed file.
  store::Hdf5Output tmp(OutputRequest{out,
                                      "run",
                                      "--out",
                                      a.has("--force"),
                                      {a.has("--bed") ? a.str("--bed") : std::string()},
                                      {}});

  // 2. The bed (unreadable file: runtime failure, exit 1).
  ProgressReport report("rodperc run", quiet, a.str("--log", ""));
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!a.has("--bed")) {
    report.line("building the bed of seed " + std::to_string(in.seed) + " (" +
                std::to_string(protocol.n_bed) + " spheres; about a minute for 3000)");
    bed = build_bed(task.bed.protocol, in.material, nullptr,
                    [&](const char* stage, double phi, long steps) {
                      char b[160];
                      std::snprintf(b, sizeof b, "bed: %s, phi %.4f, %ld steps, %.0f s", stage, phi,
                                    steps, since());
                      report.update(b);
                    });
    report.line("bed built in " + std::to_string(static_cast<long>(since())) + " s");
  }
  // The id names the inputs and the bed actually used.
  if (a.has("--bed")) task = on_given_bed(task, bed.id);
  const std::string& id = task.id;
  const BedStats stats = compute_bed_stats(bed);

  // 3. The store: the one-task campaign layout, the bed, the task (campaign::execute_task:
  // a failed task is recorded with its reason and no data, as in a sweep).
  const store::StoreLayoutSpec spec =
      campaign::layout_of_tasks("task", in.material, {task}, {store::bed_slot(bed)});
  store::StoreWriter w = store::StoreWriter::create(tmp.path(), spec);
  // Its blocks are allocated now: a disk too small fails here, not after the run.
  store::reserve_file(tmp.path(), std::filesystem::file_size(tmp.path()), "run: the store " + out);
  w.write_bed(0, bed, stats);

  const int n_rods = in.run.n_rods;
  const double t_rods = since();
  const campaign::Execution ex = campaign::execute_task(w, 0, bed, task.input, 0, [&](int done) {
    const double el = since() - t_rods;
    char b[128];
    std::snprintf(b, sizeof b, "%d/%d rods, %.1f s, eta %.0f s", done, n_rods, el,
                  done > 0 ? el / done * (n_rods - done) : 0.0);
    if (done == n_rods)
      report.line(b);
    else
      report.update(b);
  });
  const store::TaskStatus st = w.verify_task(0);
  w.close();
  if (st.state != store::TaskState::Done && st.state != store::TaskState::Failed)
    throw RuntimeFailure("run: the store's task verifies as " +
                         std::string(store::to_string(st.state)) +
                         (st.detail.empty() ? "" : ": " + st.detail));
  tmp.commit();
  if (!ex.done) {
    // Recorded in the store (status failed, its reason, no data); the exit code of a sweep
    // with a failed task, so that scripts notice.
    std::fprintf(stderr, "rodperc: run: task %s failed (recorded in %s): %s\n", id.c_str(),
                 out.c_str(), ex.failure.c_str());
    return kExitTaskFailed;
  }
  const TaskResult& res = ex.result;
  if (!quiet)
    std::printf("rodperc run: wrote %s: task %s, %d rods, %d trapped, %.2f s\n", out.c_str(),
                id.c_str(), static_cast<int>(res.rods.size()), res.trapped_count(), res.wall_s);
  return 0;
}

}  // namespace rodperc::cli
