#include "campaign/existing_store.hpp"

#include <memory>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/version.hpp"
#include "store/store.hpp"

namespace rodperc::campaign {

std::unordered_map<std::string_view, int> rows_by_id(const store::StoreInfo& info) {
  std::unordered_map<std::string_view, int> rows;
  rows.reserve(info.tasks.size());
  for (std::size_t i = 0; i < info.tasks.size(); ++i)
    rows.emplace(info.tasks[i].id, static_cast<int>(i));
  return rows;
}

void check_existing_store(const std::string& path, const SweepSpec& spec, const TaskTable& table,
                          bool allow_code_version_change) {
  std::unique_ptr<store::StoreReader> r;
  try {
    r = std::make_unique<store::StoreReader>(path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("store " + path + " cannot be opened (" + e.what() +
                     "); it is not a rodperc store or it is damaged: move it away to start afresh");
  }
  if (r->info().kind != "campaign")
    throw InputError("store " + path + " is a '" + r->info().kind +
                     "' store (rodperc run), not a campaign store: choose another --store");
  const std::string stored = r->meta("sweep");
  if (stored.empty()) throw InputError("store " + path + " records no sweep definition");
  nlohmann::json a, b = spec.to_json();
  try {
    a = nlohmann::json::parse(stored);
  } catch (const std::exception&) {
    throw InputError("store " + path + ": its recorded sweep definition is unreadable");
  }
  std::vector<std::string> diffs;
  for (const std::string& d : diff_json(a, b))
    if (d.rfind("/description", 0) != 0 && d.rfind("/name", 0) != 0 &&
        d.rfind("/run/rods_per_block", 0) != 0)  // dispatch only: may change on resume
      diffs.push_back(d);
  if (!diffs.empty()) {
    std::ostringstream os;
    os << "store " << path << " holds another sweep (store vs file): ";
    for (std::size_t i = 0; i < diffs.size() && i < 6; ++i) os << (i ? "; " : "") << diffs[i];
    if (diffs.size() > 6) os << "; ... (" << diffs.size() << " differences)";
    os << ". Use another --store, or the sweep file the store was made from";
    throw InputError(os.str());
  }
  const auto rows = rows_by_id(r->info());
  for (const Task& t : table.tasks)
    if (rows.find(t.id) == rows.end())
      throw InputError(
          "store " + path + " has no task " + t.id + " (R = " + std::to_string(t.input.size_ratio) +
          ", L* = " + std::to_string(t.Lstar) + "): it was made by another sweep or code version");
  if (r->info().code_version != kCodeVersion && !allow_code_version_change)
    throw InputError(
        "store " + path + " was written by rodperc " + r->info().code_version + ", this is " +
        kCodeVersion +
        ": mixing versions breaks reproducibility (pass --allow-version-change to resume anyway)");
}

}  // namespace rodperc::campaign
