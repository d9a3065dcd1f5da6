#pragma once
// The bytes a store occupies once created (its whole layout is allocated then), before it is
// created: `rodperc plan`, the disk check of run and sweep (campaign/resources.hpp).
#include <cstdint>

#include "store/layout.hpp"

namespace rodperc::store {

// data_bytes exactly, metadata_bytes estimated (docs/store_layout.md, "Size").
struct StoreSize {
  std::uint64_t data_bytes = 0, metadata_bytes = 0, total_bytes = 0;
  std::uint64_t traj_bytes = 0;  // of which trajectories
  std::int64_t max_rods_per_task = 0;
  int max_samples = 0;
};
StoreSize estimate_store_size(const StoreLayoutSpec& spec);
// The same from the spec's layout when the caller has it already (plan_layout(spec)): for
// 10^6 tasks a layout costs seconds and a gigabyte, so `plan` computes it once.
StoreSize estimate_store_size(const StoreLayoutSpec& spec, const StoreInfo& info);

}  // namespace rodperc::store
