// rodperc plan: validate and expand a sweep, print what it costs; writes nothing (or, with
// --manifest, only the manifest).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "bed/bed_protocol.hpp"
#include "campaign/campaign.hpp"
#include "campaign/resources.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "core/output_file.hpp"
#include "dem/percolation_run.hpp"
#include "store/space.hpp"
#include "sweep/manifest.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::cli {

namespace {

// ns per rod-step measured on the spot: the sweep's own most expensive task, with a few rods
// for about a second in a small bed of its protocol. The rods run 20 T, so that most of the
// measured steps are percolation through the bed (the free fall above it is cheaper) and
// resting rods are frozen as in the campaign.
double measure_ns_per_rod_step(const TaskTable& table, double seconds) {
  const Task& t = table.tasks[static_cast<std::size_t>(table.dispatch_order().front())];
  BedProtocol p = t.bed.protocol;
  p.n_bed = std::min(p.n_bed, 400);
  const Bed bed = build_bed(p, t.input.material);
  TaskInput in = t.input;
  in.run.n_rods = 4;
  in.run.t_end_T = 20.0;
  std::int64_t steps = 0;
  double wall = 0;
  for (int rep = 0; wall < seconds && rep < 1000; ++rep) {
    in.seed = t.input.seed + static_cast<std::uint64_t>(rep);
    const auto t0 = std::chrono::steady_clock::now();
    const TaskResult r = run_task(bed, in);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps += r.rod_steps;
  }
  return steps ? wall / static_cast<double>(steps) * 1e9 : 0.0;
}

// Memory `plan` takes per task: the task table, the store layout made from it and the beds of
// both (about 2.2 kB measured with one bed per task, 10^6 tasks: bench/plan_scaling.sh), with
// a margin. The master of `rodperc sweep` holds the same structures.
constexpr std::uint64_t kPlanBytesPerTask = 3000;

std::uint64_t peak_rss_bytes() {
  struct rusage ru {};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;  // kB on Linux
}

}  // namespace

int cmd_plan(const std::vector<std::string>& argv) {
  Args a(
      "plan",
      "rodperc plan SWEEP [--json] [--store FILE] [--ranks-per-node N] [--manifest FILE] [--rate "
      "NS]",
      "Validates a sweep file, expands it into its task table and prints the task count, the\n"
      "beds to build, the cost (rod-steps, an upper bound: trapped rods are frozen, and\n"
      "core-hours at a rate measured here in about a second), the store's size (traces of\n"
      "trace_rods included), the peak\n"
      "memory of one worker and the free space where the store goes. Refuses what rodperc\n"
      "sweep would refuse (a store larger than the free space: exit 1; a worker larger than the\n"
      "memory here: exit 2). Runs nothing, writes nothing; --manifest FILE writes the expanded\n"
      "task manifest (docs/sweep_format.md) instead.");
  a.positional("SWEEP", "sweep file (JSON)")
      .flag("--json", "print one JSON object instead of text")
      .option("--store", "FILE", "where the store will be (its free space is checked)", ".")
      .option("--ranks-per-node", "N", "workers sharing this node's memory", "1")
      .option("--manifest", "FILE", "write the task manifest to FILE")
      .flag("--force", "replace an existing --manifest file (never a store, nor SWEEP itself)")
      .option("--rate", "NS", "use this cost per rod-step [ns] instead of measuring one");
  if (!a.parse(argv)) return 0;
  if (a.has("--force") && !a.has("--manifest")) a.fail("--force applies to --manifest only");
  // The output is checked before the sweep is expanded (a refusal costs nothing).
  std::optional<OutputFile> manifest;
  if (a.has("--manifest"))
    manifest.emplace(OutputRequest{
        a.str("--manifest"), "plan", "--manifest", a.has("--force"), {a.str("SWEEP")}, {}});
  const auto t_start = std::chrono::steady_clock::now();
  const SweepSpec spec = SweepSpec::from_file(a.str("SWEEP"));
  {
    // Before expanding: a table that cannot fit is refused with the reason, not swapped in.
    const std::size_t upper = count_tasks(spec);
    const campaign::MemoryLimit lim = campaign::memory_limit();
    const double need = static_cast<double>(upper) * static_cast<double>(kPlanBytesPerTask);
    if (lim.bytes != UINT64_MAX && need > static_cast<double>(lim.bytes))
      throw InputError("plan: " + a.str("SWEEP") + " expands to up to " + std::to_string(upper) +
                       " tasks, which need about " +
                       store::human_bytes(static_cast<std::uint64_t>(need)) +
                       " of memory to plan (" + std::to_string(kPlanBytesPerTask) +
                       " bytes per task); this process may use " + store::human_bytes(lim.bytes) +
                       " (" + lim.source + "): split the sweep");
  }
  const TaskTable table = expand(spec);
  if (table.tasks.empty()) throw InputError("plan: " + a.str("SWEEP") + " expands to no task");
  if (manifest) {
    manifest->write(manifest_text(spec, table));
    manifest->commit();
    std::printf("wrote %s: %zu tasks\n", a.str("--manifest").c_str(), table.tasks.size());
    return 0;
  }
  // What sweep checks before it creates the store, with the same numbers.
  const std::string dest = a.str("--store", ".");
  const int per_node = static_cast<int>(a.integer("--ranks-per-node", 1, 1, 100000));
  // One layout for every estimate below: for 10^6 tasks each costs seconds and a gigabyte.
  campaign::Resources res;
  std::int64_t n_trace_total = 0;
  int max_samples = 0;
  {
    const store::StoreLayoutSpec spec_layout = campaign::layout_of(spec, table);
    const store::StoreInfo layout = store::plan_layout(spec_layout);
    res = campaign::estimate_resources(spec_layout, layout);
    n_trace_total = layout.n_trace_total;
    max_samples = layout.max_samples;
  }
  const store::SpaceAt space = store::space_at(dest);
  const campaign::MemoryLimit mem = campaign::memory_limit();
  campaign::check_resources(res, table.tasks.size(), dest, per_node,
                            std::filesystem::is_regular_file(dest), "plan");
  const bool measured = !a.has("--rate");
  const double ns = measured ? measure_ns_per_rod_step(table, 1.0) : a.number("--rate");
  if (!(ns > 0)) a.fail("--rate must be > 0 ns");
  const double rod_steps = static_cast<double>(table.total_est_rod_steps());
  const double core_hours = rod_steps * ns * 1e-9 / 3600.0;
  std::map<double, int> per_R;
  for (const Task& t : table.tasks) ++per_R[t.input.size_ratio];
  const auto beds = table.beds();
  const double plan_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const std::uint64_t plan_peak = peak_rss_bytes();
  const double trace_bytes = 20.0 * static_cast<double>(n_trace_total) * max_samples;
  if (a.has("--json")) {
    nlohmann::json j;
    j["sweep"] = a.str("SWEEP");
    j["tasks"] = table.tasks.size();
    j["skipped"] = table.skipped;
    j["beds"] = nlohmann::json::array();
    for (const BedKey& b : beds)
      j["beds"].push_back({{"id", b.id}, {"seed", b.protocol.seed}, {"n_bed", b.protocol.n_bed}});
    j["rod_steps"] = rod_steps;
    j["ns_per_rod_step"] = ns;
    j["rate_measured"] = measured;
    j["core_hours"] = core_hours;
    j["store_bytes"] = res.store.total_bytes;
    j["store_data_bytes"] = res.store.data_bytes;
    j["store_trajectory_bytes"] = res.store.traj_bytes;
    j["store_path"] = dest;
    j["free_bytes_at_store"] = space.free_bytes;
    j["worker_peak_memory_bytes"] = res.worker_peak_bytes;
    j["worker_peak_task"] = res.largest_task;
    j["memory_limit_bytes"] = mem.bytes;
    j["memory_limit_source"] = mem.source;
    j["trace_bytes"] = trace_bytes;
    j["traced_rods"] = n_trace_total;
    j["plan_seconds"] = plan_s;
    j["plan_peak_memory_bytes"] = plan_peak;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("sweep %s: %zu tasks", a.str("SWEEP").c_str(), table.tasks.size());
  if (!table.skipped.empty())
    std::printf(" (%zu invalid combinations skipped)", table.skipped.size());
  std::printf("\n  per R:");
  for (const auto& [R, n] : per_R) std::printf(" R=%g: %d", R, n);
  std::printf("\n  beds to build: %zu\n", beds.size());
  for (const BedKey& b : beds)
    std::printf("    %s  seed %llu, %d spheres\n", b.id.c_str(),
                static_cast<unsigned long long>(b.protocol.seed), b.protocol.n_bed);
  std::printf("  cost: %.3g rod-steps (upper bound), %.1f ns per rod-step (%s)\n", rod_steps, ns,
              measured ? "measured now" : "given");
  std::printf("  estimate: %.3g core-hours, %.3g hours on 64 workers\n", core_hours,
              core_hours / 64.0);
  std::printf("  store: %s (trajectories %s); %s free at %s\n",
              store::human_bytes(res.store.total_bytes).c_str(),
              store::human_bytes(res.store.traj_bytes).c_str(),
              store::human_bytes(space.free_bytes).c_str(), space.dir.c_str());
  std::printf("  memory: %s peak per worker (%s); %s available here (%s)\n",
              store::human_bytes(res.worker_peak_bytes).c_str(), res.largest_task.c_str(),
              store::human_bytes(mem.bytes).c_str(), mem.source.c_str());
  if (n_trace_total > 0)
    std::printf(
        "  traces: %lld traced rods, %s of full trajectories (20 B per sample; in the store's "
        "size)\n",
        static_cast<long long>(n_trace_total),
        store::human_bytes(static_cast<std::uint64_t>(trace_bytes)).c_str());
  std::printf(
      "  plan: %zu tasks planned in %.1f s%s, %s peak memory of this process (the master of "
      "rodperc sweep holds the same task table)\n",
      table.tasks.size(), plan_s, measured ? " with the rate measurement" : "",
      store::human_bytes(plan_peak).c_str());
  return 0;
}

}  // namespace rodperc::cli
