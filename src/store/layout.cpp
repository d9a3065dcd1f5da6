// The layout of a store computed from its spec (layout.hpp): offsets of every task's rows,
// resolved constituents, sample counts; nothing here touches a file.
#include "store/layout.hpp"

#include <algorithm>
#include <string>
#include <string_view>
#include <unordered_set>

#include "core/error.hpp"
#include "core/version.hpp"
#include "dem/percolation_run.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc::store {

const char* to_string(TaskState s) {
  switch (s) {
    case TaskState::Pending:
      return "pending";
    case TaskState::Done:
      return "done";
    case TaskState::Failed:
      return "failed";
    case TaskState::Corrupt:
      return "corrupt";
  }
  return "?";
}

BedSlot bed_slot(const Bed& bed) {
  BedSlot s;
  s.id = bed.id;
  s.n_spheres = static_cast<std::int64_t>(bed.size());
  s.origin = bed.origin.empty() ? "protocol" : bed.origin;
  s.protocol = bed.protocol;
  return s;
}

int StoreInfo::task_row(const std::string& id) const {
  for (std::size_t i = 0; i < tasks.size(); ++i)
    if (tasks[i].id == id) return static_cast<int>(i);
  return -1;
}

int StoreInfo::bed_index(const std::string& id) const {
  for (std::size_t i = 0; i < beds.size(); ++i)
    if (beds[i].id == id) return static_cast<int>(i);
  return -1;
}

namespace {

bool same_material(const Material& a, const Material& b) {
  return a.d_L_cm == b.d_L_cm && a.rho_g_cm3 == b.rho_g_cm3 && a.k_n_dyn_cm == b.k_n_dyn_cm &&
         a.gamma_n_g_s == b.gamma_n_g_s && a.g_cm_s2 == b.g_cm_s2;
}

}  // namespace

StoreInfo plan_layout(const StoreLayoutSpec& spec) {
  StoreInfo info;
  info.format = kStoreFormat;
  info.format_version = kStoreFormatVersion;
  info.code_version = kCodeVersion;
  info.kind = spec.kind;
  info.material = spec.material;
  info.beds = spec.beds;
  // A set of the ids, not a scan of the beds before: a sweep of 10^6 seeds has 10^6 beds.
  std::unordered_set<std::string_view> bed_ids;
  bed_ids.reserve(spec.beds.size());
  for (std::size_t b = 0; b < spec.beds.size(); ++b) {
    const BedSlot& s = spec.beds[b];
    if (s.id.empty() || s.id.size() > kIdWidth || s.id.find('/') != std::string::npos ||
        s.id == "." || s.id == "..")
      throw InputError("bed " + std::to_string(b) + ": id '" + s.id + "' must be 1 to " +
                       std::to_string(kIdWidth) + " characters without '/'");
    if (s.n_spheres < 1) throw InputError("bed '" + s.id + "': needs at least one sphere");
    if (!bed_ids.insert(s.id).second) throw InputError("bed id '" + s.id + "' appears twice");
  }
  std::int64_t rod_off = 0, cont_off = 0, trace_off = 0;
  int max_samples = 0;
  std::unordered_set<std::string_view> ids;  // views of spec's ids, which outlive it
  ids.reserve(spec.tasks.size());
  info.tasks.reserve(spec.tasks.size());
  for (std::size_t i = 0; i < spec.tasks.size(); ++i) {
    const TaskSlot& s = spec.tasks[i];
    const std::string who = "task " + std::to_string(i) + " (id " + s.id + ")";
    if (s.id.empty() || s.id.size() > kIdWidth)
      throw InputError(who + ": the id must be 1 to " + std::to_string(kIdWidth) + " characters");
    if (s.bed_index < 0 || s.bed_index >= static_cast<int>(spec.beds.size()))
      throw InputError(who + ": bed_index " + std::to_string(s.bed_index) +
                       " is outside the store's " + std::to_string(spec.beds.size()) + " beds");
    if (!same_material(s.input.material, spec.material))
      throw InputError(who + ": its material differs from the store's (one material per store)");
    TaskLayout t;
    t.id = s.id;
    t.input = s.input;
    t.bed_index = s.bed_index;
    t.bed_id = spec.beds[s.bed_index].id;
    try {
      t.geometry = task_geometry(s.input);
    } catch (const InputError& e) {
      throw InputError(who + ": " + e.what());
    }
    t.input.n = t.geometry.n;
    t.Lstar = Lstar_key(t.input.A, t.input.size_ratio);
    const TaskSampling smp = task_sampling(s.input.run, t.geometry);
    // In doubles first: n_samples is an int and overflows before it can be compared.
    const double approx_samples =
        s.input.run.t_end_T / std::max(s.input.run.sample_dt_T, t.geometry.dt_T);
    if (smp.n_samples > 100000000 || smp.n_samples < 1 || approx_samples > 1e8)
      throw InputError(
          who + ": t_end_T = " + std::to_string(s.input.run.t_end_T) +
          " with sample_dt_T = " + std::to_string(s.input.run.sample_dt_T) + " gives about " +
          std::to_string(static_cast<long long>(approx_samples)) +
          " trajectory samples per rod: at most 100000000 (lower t_end_T or raise sample_dt_T)");
    t.n_rods = s.input.run.n_rods;
    t.n_samples = smp.n_samples;
    t.sample_interval_T = smp.interval_T;
    t.rod_offset = rod_off;
    t.contact_offset = cont_off;
    t.contact_capacity = static_cast<std::int64_t>(t.n_rods) * s.input.run.contact_sample_per_rod;
    t.trace_offset = trace_off;
    t.n_trace = std::min(t.n_rods, s.input.run.trace_rods);
    rod_off += t.n_rods;
    cont_off += t.contact_capacity;
    trace_off += t.n_trace;
    max_samples = std::max(max_samples, t.n_samples);
    // A set, not a scan of the rows before: a large task table must not take O(n^2).
    if (!ids.insert(s.id).second)
      throw InputError(who + ": the id appears twice in the task table");
    info.tasks.push_back(std::move(t));
  }
  info.n_rods_total = rod_off;
  info.contact_capacity_total = cont_off;
  info.n_trace_total = trace_off;
  info.max_samples = max_samples;
  return info;
}

}  // namespace rodperc::store
