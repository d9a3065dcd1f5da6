#pragma once
// The parameter table of BedProtocol (core/parameter_table.hpp), less its seed (each task's
// bed is built with the task's own seed): the sweep reader's "bed" keys, `rodperc run
// --n-bed`, docs/sweep_format.md and validate_bed_protocol's ranges come from it.
#include <vector>

#include "bed/bed.hpp"
#include "core/parameter_table.hpp"

namespace rodperc {

const std::vector<Parameter<BedProtocol>>& bed_parameters();

}  // namespace rodperc
