#include "campaign/check_resources.hpp"

#include "campaign/layout_of.hpp"
#include "store/space.hpp"

namespace rodperc::campaign {

void check_resources(const SweepSpec& spec, const TaskTable& table, const std::string& manifest,
                     const std::string& store_path, int workers_here, bool store_exists,
                     const std::string& who) {
  check_resources(estimate_resources(layout_of(spec, table, manifest)), table.tasks.size(),
                  store_path, workers_here, store_exists, who);
}

void check_resources(const Resources& r, std::size_t n_tasks, const std::string& store_path,
                     int workers_here, bool store_exists, const std::string& who) {
  // The disk first: it does not depend on where the job runs.
  if (!store_exists)
    store::require_space(
        store_path, r.store.total_bytes, r.store.total_bytes,
        who + ": the store " + store_path + " (" + std::to_string(n_tasks) + " tasks)");
  require_memory(
      r.worker_peak_bytes, workers_here, who + ": " + r.largest_task,
      "lower run.n_rods or run.t_end_T, raise run.sample_dt_T, or run fewer ranks per node");
}

}  // namespace rodperc::campaign
