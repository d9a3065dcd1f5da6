#pragma once
// The parameter table of Material (core/parameter_table.hpp): the sweep reader's "material"
// keys, `rodperc run`'s material options, docs/sweep_format.md and validate_material's ranges
// come from it.
#include <vector>

#include "core/parameter_table.hpp"
#include "core/units.hpp"

namespace rodperc {

const std::vector<Parameter<Material>>& material_parameters();

}  // namespace rodperc
