#include "app/plan_sweep.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "bed/bed_protocol.hpp"
#include "campaign/check_resources.hpp"
#include "campaign/layout_of.hpp"
#include "core/error.hpp"
#include "dem/percolation_run.hpp"
#include "sweep/manifest.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc::app {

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

SweepPlan plan_sweep(const PlanRequest& req) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::string& sweep = req.sweep_path;
  const SweepSpec spec = SweepSpec::from_file(sweep);
  {
    // Before expanding: a table that cannot fit is refused with the reason, not swapped in.
    const std::size_t upper = count_tasks(spec);
    const campaign::MemoryLimit lim = campaign::memory_limit();
    const double need = static_cast<double>(upper) * static_cast<double>(kPlanBytesPerTask);
    if (lim.bytes != UINT64_MAX && need > static_cast<double>(lim.bytes))
      throw InputError("plan: " + sweep + " expands to up to " + std::to_string(upper) +
                       " tasks, which need about " +
                       store::human_bytes(static_cast<std::uint64_t>(need)) +
                       " of memory to plan (" + std::to_string(kPlanBytesPerTask) +
                       " bytes per task); this process may use " + store::human_bytes(lim.bytes) +
                       " (" + lim.source + "): split the sweep");
  }
  const TaskTable table = expand(spec);
  if (table.tasks.empty()) throw InputError("plan: " + sweep + " expands to no task");
  SweepPlan plan;
  plan.tasks = table.tasks.size();
  if (req.manifest) {
    req.manifest->write(manifest_text(spec, table));
    req.manifest->commit();
    return plan;
  }
  // What sweep checks before it creates the store, with the same numbers.
  const std::string& dest = req.store_path;
  const int per_node = req.ranks_per_node;
  // One layout for every estimate below: for 10^6 tasks each costs seconds and a gigabyte.
  campaign::Resources& res = plan.resources;
  int max_samples = 0;
  {
    const store::StoreLayoutSpec spec_layout = campaign::layout_of(spec, table);
    const store::StoreInfo layout = store::plan_layout(spec_layout);
    res = campaign::estimate_resources(spec_layout, layout);
    plan.traced_rods = layout.n_trace_total;
    max_samples = layout.max_samples;
  }
  plan.space = store::space_at(dest);
  plan.memory = campaign::memory_limit();
  campaign::check_resources(res, table.tasks.size(), dest, per_node,
                            std::filesystem::is_regular_file(dest), "plan");
  plan.rate_measured = !(req.rate_ns > 0);
  plan.ns_per_rod_step = plan.rate_measured ? measure_ns_per_rod_step(table, 1.0) : req.rate_ns;
  plan.rod_steps = static_cast<double>(table.total_est_rod_steps());
  plan.core_hours = plan.rod_steps * plan.ns_per_rod_step * 1e-9 / 3600.0;
  for (const Task& t : table.tasks) ++plan.tasks_per_R[t.input.size_ratio];
  plan.beds = table.beds();
  plan.skipped = table.skipped;
  plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  plan.peak_memory_bytes = peak_rss_bytes();
  plan.trace_bytes = 20.0 * static_cast<double>(plan.traced_rods) * max_samples;
  return plan;
}

}  // namespace rodperc::app
