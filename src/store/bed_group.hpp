#pragma once
// Internal: the /beds/<id>/ group, shared by stores and standalone bed files
// (docs/store_layout.md, "Beds"). Creation is collective metadata; the data are written later
// by one rank with independent writes, then the bed's completion record.
#include <cstdint>
#include <string>

#include "bed/bed.hpp"
#include "bed/bed_stats.hpp"
#include "store/h5.hpp"
#include "store/layout.hpp"

namespace rodperc::store::detail {

// Creates /beds/<slot.id> with its datasets (sized from the slot) and attributes.
void create_bed_group(hid_t beds, const BedSlot& slot, const std::string& file);
// Bytes of the bed's datasets (data only, as create_bed_group allocates them).
std::uint64_t bed_group_bytes(const BedSlot& slot);
BedSlot read_bed_slot(hid_t beds, const std::string& id, const std::string& file);
// Writes positions, diameters, box, statistics, then the completion record.
void write_bed_group(hid_t beds, const BedSlot& slot, const Bed& bed, const BedStats& stats,
                     const std::string& file);
TaskStatus verify_bed_group(hid_t beds, const std::string& id, const std::string& file);
Bed read_bed_group(hid_t beds, const std::string& id, const std::string& file);
BedStats read_bed_stats_group(hid_t beds, const std::string& id, const std::string& file);

// Completion records: kRecordMagic and RecordState (layout.hpp).

// Material attributes on an object (root of a store, or a bed group).
void write_material_attrs(hid_t obj, const Material& m, const std::string& file);
Material read_material_attrs(hid_t obj, const std::string& file);

}  // namespace rodperc::store::detail
