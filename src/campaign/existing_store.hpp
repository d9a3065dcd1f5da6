#pragma once
// What a campaign checks of a store that exists before it resumes it, and the look-up of its
// rows by task id.
#include <string>
#include <string_view>
#include <unordered_map>

#include "store/layout.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::campaign {

// Store rows by task id, for one look-up per task instead of StoreInfo::task_row's scan per
// task (quadratic: hours for a store of 10^6 tasks). The keys view info's ids.
std::unordered_map<std::string_view, int> rows_by_id(const store::StoreInfo& info);

// The store at `path` must hold this sweep (as created from it) and every task of `table`, and
// have been written by this code version unless `allow_code_version_change`: InputError
// otherwise.
void check_existing_store(const std::string& path, const SweepSpec& spec, const TaskTable& table,
                          bool allow_code_version_change);

}  // namespace rodperc::campaign
