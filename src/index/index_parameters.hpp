#pragma once
// The parameter table of IndexParams (core/parameter_table.hpp): every parameter that changes a
// result of the index, under the name of its /index attribute. `rodperc index` makes its
// options (the lines with a CLI name), its checks and the attributes it records from it, and
// the parameter table of docs/index.md is generated from it.
#include <vector>

#include "core/parameter_table.hpp"
#include "index/campaign_index.hpp"

namespace rodperc::index {

const std::vector<Parameter<IndexParams>>& index_parameters();

// Every range of the table, then stop_speed_approach_lo_d_L < stop_speed_approach_hi_d_L.
// InputError "index.<name> = <value> is invalid: need <condition>".
void validate_index_params(const IndexParams& p);

// The key table of docs/index.md, "Parameters of the index".
std::string index_parameter_markdown();

}  // namespace rodperc::index
