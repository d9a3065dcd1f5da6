// rodperc plan: validate and expand a sweep, print what it costs; writes nothing (or, with
// --manifest, only the manifest).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/plan_sweep.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "core/output_file.hpp"
#include "store/space.hpp"

namespace rodperc::cli {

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
  app::PlanRequest req;
  req.sweep_path = a.str("SWEEP");
  req.store_path = a.str("--store", ".");
  req.ranks_per_node = static_cast<int>(a.integer("--ranks-per-node", 1, 1, 100000));
  if (a.has("--rate")) {
    req.rate_ns = a.number("--rate");
    if (!(req.rate_ns > 0)) a.fail("--rate must be > 0 ns");
  }
  req.manifest = manifest ? &*manifest : nullptr;
  const app::SweepPlan plan = app::plan_sweep(req);
  if (manifest) {
    std::printf("wrote %s: %zu tasks\n", a.str("--manifest").c_str(), plan.tasks);
    return 0;
  }
  const campaign::Resources& res = plan.resources;
  if (a.has("--json")) {
    nlohmann::json j;
    j["sweep"] = a.str("SWEEP");
    j["tasks"] = plan.tasks;
    j["skipped"] = plan.skipped;
    j["beds"] = nlohmann::json::array();
    for (const BedKey& b : plan.beds)
      j["beds"].push_back({{"id", b.id}, {"seed", b.protocol.seed}, {"n_bed", b.protocol.n_bed}});
    j["rod_steps"] = plan.rod_steps;
    j["ns_per_rod_step"] = plan.ns_per_rod_step;
    j["rate_measured"] = plan.rate_measured;
    j["core_hours"] = plan.core_hours;
    j["store_bytes"] = res.store.total_bytes;
    j["store_data_bytes"] = res.store.data_bytes;
    j["store_trajectory_bytes"] = res.store.traj_bytes;
    j["store_path"] = req.store_path;
    j["free_bytes_at_store"] = plan.space.free_bytes;
    j["worker_peak_memory_bytes"] = res.worker_peak_bytes;
    j["worker_peak_task"] = res.largest_task;
    j["memory_limit_bytes"] = plan.memory.bytes;
    j["memory_limit_source"] = plan.memory.source;
    j["trace_bytes"] = plan.trace_bytes;
    j["traced_rods"] = plan.traced_rods;
    j["plan_seconds"] = plan.seconds;
    j["plan_peak_memory_bytes"] = plan.peak_memory_bytes;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("sweep %s: %zu tasks", a.str("SWEEP").c_str(), plan.tasks);
  if (!plan.skipped.empty())
    std::printf(" (%zu invalid combinations skipped)", plan.skipped.size());
  std::printf("\n  per R:");
  for (const auto& [R, n] : plan.tasks_per_R) std::printf(" R=%g: %d", R, n);
  std::printf("\n  beds to build: %zu\n", plan.beds.size());
  for (const BedKey& b : plan.beds)
    std::printf("    %s  seed %llu, %d spheres\n", b.id.c_str(),
                static_cast<unsigned long long>(b.protocol.seed), b.protocol.n_bed);
  std::printf("  cost: %.3g rod-steps (upper bound), %.1f ns per rod-step (%s)\n", plan.rod_steps,
              plan.ns_per_rod_step, plan.rate_measured ? "measured now" : "given");
  std::printf("  estimate: %.3g core-hours, %.3g hours on 64 workers\n", plan.core_hours,
              plan.core_hours / 64.0);
  std::printf("  store: %s (trajectories %s); %s free at %s\n",
              store::human_bytes(res.store.total_bytes).c_str(),
              store::human_bytes(res.store.traj_bytes).c_str(),
              store::human_bytes(plan.space.free_bytes).c_str(), plan.space.dir.c_str());
  std::printf("  memory: %s peak per worker (%s); %s available here (%s)\n",
              store::human_bytes(res.worker_peak_bytes).c_str(), res.largest_task.c_str(),
              store::human_bytes(plan.memory.bytes).c_str(), plan.memory.source.c_str());
  if (plan.traced_rods > 0)
    std::printf(
        "  traces: %lld traced rods, %s of full trajectories (20 B per sample; in the store's "
        "size)\n",
        static_cast<long long>(plan.traced_rods),
        store::human_bytes(static_cast<std::uint64_t>(plan.trace_bytes)).c_str());
  std::printf(
      "  plan: %zu tasks planned in %.1f s%s, %s peak memory of this process (the master of "
      "rodperc sweep holds the same task table)\n",
      plan.tasks, plan.seconds, plan.rate_measured ? " with the rate measurement" : "",
      store::human_bytes(plan.peak_memory_bytes).c_str());
  return 0;
}

}  // namespace rodperc::cli
