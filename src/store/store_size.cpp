// The size of a store from its spec (store_size.hpp): the schema's datasets sized by the
// layout, plus an estimate of HDF5's metadata.
#include "store/store_size.hpp"

#include <algorithm>

#include "store/bed_group.hpp"
#include "store/schema.hpp"

namespace rodperc::store {

using namespace schema;

StoreSize estimate_store_size(const StoreLayoutSpec& spec) {
  return estimate_store_size(spec, plan_layout(spec));
}

StoreSize estimate_store_size(const StoreLayoutSpec& spec, const StoreInfo& info) {
  StoreSize z;
  const auto nt = static_cast<std::uint64_t>(info.tasks.size());
  const auto rods = static_cast<std::uint64_t>(info.n_rods_total);
  const auto contacts = static_cast<std::uint64_t>(info.contact_capacity_total);
  std::uint64_t datasets = 0;
  for (const Column& c : table_columns()) {
    z.data_bytes += nt * elem_size(c.ty, c.strw);
    ++datasets;
  }
  z.data_bytes += nt * (4 + 4 + 32);   // attempts, rank, completion
  z.data_bytes += rods * (4 + 4 + 8);  // rods/task_row, rods/rod, rods/checksum
  datasets += 6;
  for (const Field& f : result_fields()) {
    const std::uint64_t es = elem_size(f.ty, f.strw);
    const std::uint64_t w = per_sample(f) ? static_cast<std::uint64_t>(info.max_samples)
                                          : static_cast<std::uint64_t>(std::max(f.width, 1));
    const auto traced = static_cast<std::uint64_t>(info.n_trace_total);
    switch (f.span) {
      case Span::Task:
        z.data_bytes += nt * w * es;
        break;
      case Span::Rod:
        z.data_bytes += rods * w * es;
        break;
      case Span::Traj:
        z.data_bytes += rods * w * es;
        z.traj_bytes += rods * w * es;
        break;
      case Span::Trace:
        z.data_bytes += traced * w * es;
        z.traj_bytes += traced * w * es;
        break;
      case Span::Contact:
        z.data_bytes += contacts * w * es;
        break;
    }
    ++datasets;
  }
  for (const BedSlot& b : info.beds) {
    z.data_bytes += detail::bed_group_bytes(b) + kIdWidth;
    datasets += 24;
  }
  for (const auto& [name, text] : spec.meta) {
    z.data_bytes += text.size() + 1;
    ++datasets;
  }
  // HDF5 metadata: object headers with their units/description attributes (about 500 bytes
  // per dataset, measured on the tiny and single-task stores), the root attributes and the
  // superblock. Rounded up: the estimate should not fall below the real file.
  z.metadata_bytes = 8 * 1024 + datasets * 512;
  z.total_bytes = z.data_bytes + z.metadata_bytes;
  z.max_rods_per_task = 0;
  z.max_samples = info.max_samples;
  for (const TaskLayout& t : info.tasks)
    z.max_rods_per_task = std::max<std::int64_t>(z.max_rods_per_task, t.n_rods);
  return z;
}

}  // namespace rodperc::store
