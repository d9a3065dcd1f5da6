#include "campaign/layout_of.hpp"

#include <string_view>
#include <unordered_map>

#include "core/error.hpp"

namespace rodperc::campaign {

store::StoreLayoutSpec layout_of_tasks(const std::string& kind, const Material& material,
                                       const std::vector<Task>& tasks,
                                       std::vector<store::BedSlot> beds) {
  store::StoreLayoutSpec s;
  s.kind = kind;
  s.material = material;
  s.beds = std::move(beds);
  // Hashed: a sweep of 10^6 seeds has 10^6 beds, and an ordered map of them took seconds.
  std::unordered_map<std::string_view, int> bed_index;
  bed_index.reserve(s.beds.size());
  for (std::size_t b = 0; b < s.beds.size(); ++b)
    bed_index.emplace(s.beds[b].id, static_cast<int>(b));
  s.tasks.reserve(tasks.size());
  for (const Task& t : tasks) {
    const auto it = bed_index.find(t.bed.id);
    if (it == bed_index.end())
      throw InputError("task " + t.id + ": its bed " + t.bed.id + " is not among the store's " +
                       std::to_string(s.beds.size()) + " beds");
    s.tasks.push_back({t.id, t.input, it->second});
  }
  return s;
}

store::StoreLayoutSpec layout_of(const SweepSpec& spec, const TaskTable& table,
                                 const std::string& manifest) {
  std::vector<store::BedSlot> slots;
  const std::vector<BedKey> beds = table.beds();
  slots.reserve(beds.size());
  for (const BedKey& b : beds) {
    store::BedSlot slot;
    slot.id = b.id;
    slot.n_spheres = b.protocol.n_bed;
    slot.origin = "protocol";
    slot.protocol = b.protocol;
    slots.push_back(slot);
  }
  store::StoreLayoutSpec s =
      layout_of_tasks("campaign", spec.material, table.tasks, std::move(slots));
  s.meta["sweep"] = spec.to_json().dump(2);
  if (!manifest.empty()) s.meta["manifest"] = manifest;
  return s;
}

}  // namespace rodperc::campaign
