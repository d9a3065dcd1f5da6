#pragma once
// What a campaign (or one task) will need, estimated before anything runs: the store's bytes
// (its whole layout is allocated at creation) and the peak memory of one worker, checked
// against the free disk at the store and the memory this process may use. `plan`, `sweep` and
// `run` refuse with the same numbers, naming the keys that set them.
#include <cstdint>
#include <string>

#include "store/layout.hpp"
#include "store/store_size.hpp"

namespace rodperc::campaign {

struct Resources {
  store::StoreSize store;               // bytes of the store
  std::uint64_t worker_peak_bytes = 0;  // memory of one worker at its largest task
  std::string largest_task;  // what sets worker_peak_bytes: "task ID (R, L*, rods, samples)"
  std::int64_t largest_rods = 0;
  int largest_samples = 0;
};
Resources estimate_resources(const store::StoreLayoutSpec& spec);
// The same from the layout of `spec` (store::plan_layout(spec)) when the caller has it.
Resources estimate_resources(const store::StoreLayoutSpec& spec, const store::StoreInfo& info);

// The memory this process may use: the smallest of MemAvailable (/proc/meminfo), the cgroup's
// memory.max (Slurm jobs) and RLIMIT_AS (ulimit -v), with which of them it is.
struct MemoryLimit {
  std::uint64_t bytes = UINT64_MAX;
  std::string source = "unknown";
};
MemoryLimit memory_limit();

// InputError when `per_worker` x `workers_here` does not fit memory_limit(): "<what> needs
// about N of memory per worker (W workers here); this machine allows M (source)". `hint` says
// which keys to change.
void require_memory(std::uint64_t per_worker, int workers_here, const std::string& what,
                    const std::string& hint);

}  // namespace rodperc::campaign
