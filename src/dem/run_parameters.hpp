#pragma once
// The parameter table of RunParams (core/parameter_table.hpp): every run parameter once, with
// its unit, valid range, help and task-id rule. The sweep reader, the store's task columns,
// `rodperc run`'s options and docs/sweep_format.md are generated from it; validate_run_params
// is the check run_task applies before any rod moves.
#include <vector>

#include "core/parameter_table.hpp"
#include "dem/task.hpp"

namespace rodperc {

const std::vector<Parameter<RunParams>>& run_parameters();

// Every range of the table, then the rules across fields (sample_dt_T <= t_end_T). InputError
// "run.<name> = <value> is invalid: need <condition>".
void validate_run_params(const RunParams& p);

// The words of ContactModel ("hooke", "hertz").
const char* contact_model_name(ContactModel m);

}  // namespace rodperc
