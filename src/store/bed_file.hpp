#pragma once
// Standalone bed files (`rodperc bed`): format "rodperc-bed", one bed under /beds/<id>, in the
// same group layout as a store's beds (bed_group.hpp).
#include <functional>
#include <string>

#include "bed/bed.hpp"
#include "bed/bed_check.hpp"
#include "bed/bed_stats.hpp"
#include "core/output_file.hpp"
#include "core/units.hpp"

namespace rodperc::store {

// Computes the bed statistics and writes the bed file through the output gate
// (hdf5_output.hpp: an existing file only with out.force, never a campaign store).
// `before_commit`, when given, is called with the temporary file's path once the bed is in it
// (to add to the new file, e.g. its pore network, before it appears at out.path).
void write_bed_h5(const Bed& bed, const OutputRequest& out, const Material* material = nullptr,
                  const std::function<void(const std::string& tmp_path)>& before_commit = {});
// For library callers: a file at `path`, replacing an existing one (the gate's other rules hold).
void write_bed_h5(const Bed& bed, const std::string& path, const Material* material = nullptr);
// A bed file or a store (`bed_id` picks one when the store holds several), bit-exact.
Bed read_bed_h5(const std::string& path, const std::string& bed_id = "");
BedStats read_bed_stats_h5(const std::string& path, const std::string& bed_id = "");

// A bed from a bed file, a store (HDF5, by signature) or a text file. RuntimeFailure (exit 1)
// when the file cannot be read; InputError (exit 2) when it is missing, foreign, its content
// is malformed, or it is not a bed (check_bed: diameters, coordinates, overlaps beyond check).
Bed load_bed_file(const std::string& path, const std::string& bed_id = "",
                  const BedCheck& check = {});

}  // namespace rodperc::store
