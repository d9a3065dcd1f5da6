#pragma once
// Text import/export of beds (docs/physics.md section 5), so that packings made elsewhere (another
// DEM code, X-ray tomography) can be used. Format, lengths in d_L:
//
//   # comment (anything after '#' is ignored; blank lines too)
//   box Lx Ly Lz        periodic in x, y and z; must come before the spheres
//   x y z [d]           one sphere per line; d defaults to 1
//
// Numbers are separated by whitespace and/or commas. Positions are wrapped into the bed
// convention x in [0, Lx), y in [0, Ly), z in [-Lz, 0) (a file in z in [0, Lz) is fine).
#include <istream>
#include <string>

#include "bed/bed.hpp"
#include "bed/bed_check.hpp"
#include "core/output_file.hpp"

namespace rodperc {

// Throws InputError "<name>:<line>: <what is wrong>" on malformed input and on a bed that is
// not one (check_bed: diameters, coordinates more than one box length outside the box,
// overlaps beyond check's tolerance). The id is a hash of the parsed box and spheres; origin is
// "import:<name>".
Bed read_bed_text_stream(std::istream& in, const std::string& name, const BedCheck& check = {});
Bed read_bed_text(const std::string& path, const BedCheck& check = {});

// Shortest round-trip decimal for every number (reading it back gives the same doubles).
// Through the output gate (core/output_file.hpp): a temporary file beside the path, renamed
// into place, so a failure leaves no partial file; InputError when a rule of the gate refuses,
// RuntimeFailure naming the path when it cannot write.
void write_bed_text(const Bed& bed, const OutputRequest& out);
// The text write_bed_text writes.
std::string bed_text(const Bed& bed);
// For library callers: a file at `path`, replacing an existing one (the gate's other rules hold).
void write_bed_text(const Bed& bed, const std::string& path);

// The id an imported bed gets: hash of the box and the spheres.
std::string bed_content_id(const Bed& bed);

}  // namespace rodperc
