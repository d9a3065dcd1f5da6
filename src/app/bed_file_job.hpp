#pragma once
// `rodperc bed`: a bed file written from one of three sources: the paper's protocol for a
// seed, a bed made elsewhere (imported), or the bed of a bed file or store (exported, as text
// or HDF5).
#include <functional>
#include <string>

#include "bed/bed.hpp"
#include "bed/bed_check.hpp"
#include "bed/bed_protocol.hpp"
#include "core/output_file.hpp"

namespace rodperc::app {

struct BedJob {
  enum class Source { Build, Import, Export };
  Source source = Source::Build;
  BedProtocol protocol;  // Build
  std::string input;     // Import, Export: a text bed, a bed file or a store
  std::string bed_id;    // which bed of a file holding several ("": its only one)
  BedCheck check;        // what a bed read from `input` must be
  bool text = true;      // Export: text, else HDF5 (Build and Import write HDF5)
  OutputRequest out;
};

// Progress of a build (minutes for a large bed): `line` always shown, `update` rate-limited.
struct BedProgress {
  std::function<void(const std::string&)> line, update;
};

// The output's rules are checked before the work (a refusal before a build, not after it);
// returns the bed written. InputError for an invalid protocol (prefixed "bed: ") or a bed
// read from a file that fails its check.
Bed write_bed_file(const BedJob& job, const BedProgress& progress);

}  // namespace rodperc::app
