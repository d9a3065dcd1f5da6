#include "campaign/resources.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "dem/rod_block.hpp"
#include "dem/task.hpp"
#include "store/space.hpp"

namespace rodperc::campaign {

namespace {

// Memory of one task in a worker: the result (per rod: its RodResult, three float trajectories
// of n_samples and the sampled contact points; the traces of traced rods), the same again packed
// for the store's write (padded to the store's max_samples), the buffers of the rod being
// integrated (arrest ticks, percolating samples), the bed with its neighbour grid and candidate
// lists, and the process itself.
constexpr std::uint64_t kProcessBytes = 64ull << 20;
constexpr std::uint64_t kBedBytesPerSphere = 512;

std::uint64_t task_peak(const store::TaskLayout& t, int max_samples, std::int64_t n_spheres) {
  const auto rods = static_cast<std::uint64_t>(t.n_rods);
  const auto per_rod_result =
      sizeof(RodResult) + 12ull * static_cast<std::uint64_t>(t.n_samples) +
      12ull * static_cast<std::uint64_t>(t.input.run.contact_sample_per_rod);
  const auto per_rod_packed =
      256ull + 12ull * static_cast<std::uint64_t>(max_samples) +
      12ull * static_cast<std::uint64_t>(t.input.run.contact_sample_per_rod);
  // Traced rods: five more float series per sample, in the result and packed again.
  const auto traced =
      static_cast<std::uint64_t>(std::max(0, std::min(t.input.run.trace_rods, t.n_rods)));
  const auto trace = traced * 40ull * static_cast<std::uint64_t>(max_samples);
  // The rods being integrated (RodBlock::kRodsInFlight at once on the SIMD path, one on the
  // scalar path): each its arrest ticks (32 B per arrest_resolution, src/dem/arrest_tracker.hpp)
  // and its buffered percolating samples (about 64 B each, plus 16 B per contact).
  const double ticks = 1.01 * t.input.run.t_end_T / t.input.run.arrest_resolution_T + 2;
  const auto one_rod =
      static_cast<std::uint64_t>(32.0 * ticks) + 96ull * static_cast<std::uint64_t>(t.n_samples);
  const auto in_flight = std::min<std::uint64_t>(rods, RodBlock::kRodsInFlight);
  return kProcessBytes + rods * (per_rod_result + per_rod_packed) + trace + in_flight * one_rod +
         kBedBytesPerSphere * static_cast<std::uint64_t>(std::max<std::int64_t>(n_spheres, 0));
}

std::uint64_t meminfo_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  return UINT64_MAX;
}

std::uint64_t cgroup_max() {
  for (const char* p :
       {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(p);
    std::string v;
    if (in >> v && v != "max") {
      try {
        const std::uint64_t b = std::stoull(v);
        if (b > 0 && b < (1ull << 60)) return b;
      } catch (...) {
      }
    }
  }
  return UINT64_MAX;
}

}  // namespace

Resources estimate_resources(const store::StoreLayoutSpec& spec) {
  return estimate_resources(spec, store::plan_layout(spec));
}

Resources estimate_resources(const store::StoreLayoutSpec& spec, const store::StoreInfo& info) {
  Resources r;
  r.store = store::estimate_store_size(spec, info);
  std::int64_t all_spheres = 0;  // a worker keeps every bed it has built
  for (const store::BedSlot& b : info.beds) all_spheres += b.n_spheres;
  for (const store::TaskLayout& t : info.tasks) {
    const std::uint64_t p = task_peak(t, info.max_samples, all_spheres);
    if (p > r.worker_peak_bytes) {
      r.worker_peak_bytes = p;
      std::ostringstream os;
      os << "task " << t.id << " (R " << t.input.size_ratio << ", A " << t.input.A << ", "
         << t.n_rods << " rods, " << t.n_samples << " samples per rod)";
      r.largest_task = os.str();
      r.largest_rods = t.n_rods;
      r.largest_samples = t.n_samples;
    }
  }
  return r;
}

MemoryLimit memory_limit() {
  MemoryLimit m;
  const std::uint64_t avail = meminfo_available();
  if (avail < m.bytes) m = {avail, "MemAvailable in /proc/meminfo"};
  const std::uint64_t cg = cgroup_max();
  if (cg < m.bytes) m = {cg, "the cgroup's memory.max (the job's memory limit)"};
  struct rlimit rl {};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < m.bytes)
    m = {static_cast<std::uint64_t>(rl.rlim_cur), "the address space limit (ulimit -v)"};
  return m;
}

void require_memory(std::uint64_t per_worker, int workers_here, const std::string& what,
                    const std::string& hint) {
  const MemoryLimit lim = memory_limit();
  const int w = std::max(workers_here, 1);
  if (lim.bytes == UINT64_MAX) return;
  // The address space limit is per process; the others are shared by the workers here.
  const std::uint64_t allowed = lim.source.find("ulimit") != std::string::npos
                                    ? lim.bytes
                                    : lim.bytes / static_cast<std::uint64_t>(w);
  if (per_worker <= allowed) return;
  std::string msg =
      what + " needs about " + store::human_bytes(per_worker) + " of memory" +
      (w > 1 ? " per worker (" + std::to_string(w) + " workers on this node)" : std::string()) +
      "; " +
      (w > 1 && lim.source.find("ulimit") == std::string::npos ? "each may use "
                                                               : "this process may use ") +
      store::human_bytes(allowed) + " (" + lim.source + ")";
  if (!hint.empty()) msg += ": " + hint;
  throw InputError(msg);
}

}  // namespace rodperc::campaign
