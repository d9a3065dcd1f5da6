// Task manifests (parse_manifest): bad input must be an InputError; an accepted manifest,
// written again, must read back to the same tasks in the same order.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_reader.hpp"
#include "sweep/json_reader.hpp"
#include "sweep/manifest.hpp"

namespace {

// The reader expands the embedded sweep whatever the task list (up to a million tasks, as the
// format allows), at about 2.5 ms a task in this build: a sweep of 4000 tasks is a timeout of a
// cost the format allows, not a bug, and sweeps of hundreds slow every run of their mutations.
// Inputs whose sweep has more tasks than this are left out; every other one is read.
constexpr double kMaxTasks = 100;

// Tasks of the manifest's sweep; 0 when the reader would refuse it anyway.
double sweep_tasks(const std::string& text) {
  using namespace rodperc;
  nlohmann::json j;
  if (!fuzz::accepts([&] { j = json_input::parse_strict(text, "<fuzz>"); })) return 0;
  if (!j.is_object() || !j.contains("sweep")) return 0;
  SweepSpec spec;
  if (!fuzz::accepts([&] { spec = SweepSpec::from_json_at(j["sweep"], "<fuzz>", "/sweep"); }))
    return 0;
  double n = static_cast<double>(spec.tasks.size());
  for (const GridSpec& g : spec.grids)
    n += static_cast<double>(g.R.size()) * static_cast<double>(g.values.size()) *
         static_cast<double>(g.n.size()) *
         static_cast<double>(std::max<std::size_t>(1, g.mu.size())) *
         static_cast<double>(g.seeds.size());
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rodperc;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (sweep_tasks(text) > kMaxTasks) return 0;
  Manifest m;
  if (!fuzz::accepts([&] { m = parse_manifest(text, "<fuzz>"); })) return 0;
  const std::string written = manifest_text(m.sweep, m.table);
  Manifest again;
  if (!fuzz::accepts([&] { again = parse_manifest(written, "<written>"); }))
    fuzz::finding("a manifest written from an accepted one is refused:\n" + written);
  if (again.table.tasks.size() != m.table.tasks.size())
    fuzz::finding("a rewritten manifest has another number of tasks:\n" + written);
  for (std::size_t i = 0; i < m.table.tasks.size(); ++i)
    if (again.table.tasks[i].id != m.table.tasks[i].id)
      fuzz::finding("a rewritten manifest lists other tasks:\n" + written);
  return 0;
}
