// rodperc status: per (R, L*) done / pending / failed / corrupt of a store, also while a sweep
// writes it; --pending-manifest writes the unfinished tasks as a manifest for resubmission.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/store_status.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "core/output_file.hpp"

namespace rodperc::cli {

int cmd_status(const std::vector<std::string>& argv) {
  Args a(
      "status", "rodperc status STORE [--json] [--pending-manifest FILE]",
      "Verifies every task of a store (checksums of what was written) and prints per (R, L*)\n"
      "how many are done, pending, failed and corrupt. Safe while a sweep is writing the store.");
  a.positional("STORE", "campaign or single-task store (HDF5)")
      .flag("--json", "print one JSON object")
      .option("--pending-manifest", "FILE", "write the tasks that are not done as a manifest")
      .flag("--force",
            "replace an existing --pending-manifest file (never a store, nor STORE itself)");
  if (!a.parse(argv)) return 0;
  const std::string path = a.str("STORE");
  if (a.has("--force") && !a.has("--pending-manifest"))
    a.fail("--force applies to --pending-manifest only");
  // status is a reader: its one output is checked before the store is read, and is never a
  // store (of any format) or STORE itself.
  std::optional<OutputFile> manifest;
  if (a.has("--pending-manifest"))
    manifest.emplace(OutputRequest{
        a.str("--pending-manifest"), "status", "--pending-manifest", a.has("--force"), {path}, {}});
  const app::StoreStatus s = app::store_status(path, manifest ? &*manifest : nullptr);
  if (manifest)
    std::fprintf(stderr, "wrote %s: %zu tasks not done\n", a.str("--pending-manifest").c_str(),
                 s.manifest_tasks);
  if (a.has("--json")) {
    nlohmann::json j;
    j["store"] = path;
    j["kind"] = s.kind;
    j["code_version"] = s.code_version;
    j["total"] = s.tasks.size();
    j["done"] = s.all.done;
    j["pending"] = s.all.pending;
    j["failed"] = s.all.failed;
    j["corrupt"] = s.all.corrupt;
    j["partial"] = s.partial;  // unfinished tasks with some rods stored (blocks)
    j["partial_rods_stored"] = s.partial_stored;
    j["partial_rods"] = s.partial_rods;
    j["groups"] = nlohmann::json::array();
    for (const auto& [k, c] : s.groups)
      j["groups"].push_back({{"R", k.first},
                             {"Lstar", k.second},
                             {"done", c.done},
                             {"pending", c.pending},
                             {"failed", c.failed},
                             {"corrupt", c.corrupt}});
    j["tasks"] = nlohmann::json::array();
    for (std::size_t i = 0; i < s.tasks.size(); ++i) {
      const app::TaskStatusRow& t = s.tasks[i];
      j["tasks"].push_back({{"row", i},
                            {"id", t.id},
                            {"R", t.R},
                            {"Lstar", t.Lstar},
                            {"n", t.n},
                            {"seed", t.seed},
                            {"state", store::to_string(t.status.state)},
                            {"attempts", t.attempts},
                            {"rods", t.rods},
                            {"rods_stored", t.rods_stored},
                            {"detail", t.status.detail}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu tasks: %d done, %d pending, %d failed, %d corrupt\n", path.c_str(),
              s.tasks.size(), s.all.done, s.all.pending, s.all.failed, s.all.corrupt);
  if (s.partial > 0)
    std::printf(
        "%d unfinished tasks have %lld of their %lld rods stored (blocks; resume keeps them)\n",
        s.partial, static_cast<long long>(s.partial_stored),
        static_cast<long long>(s.partial_rods));
  std::printf("%8s %8s %6s %8s %7s %8s\n", "R", "L*", "done", "pending", "failed", "corrupt");
  for (const auto& [k, c] : s.groups)
    std::printf("%8g %8g %6d %8d %7d %8d\n", k.first, k.second, c.done, c.pending, c.failed,
                c.corrupt);
  for (const app::TaskStatusRow& t : s.tasks)
    if (t.status.state == store::TaskState::Failed || t.status.state == store::TaskState::Corrupt)
      std::printf("  %s %s: %s\n", t.id.c_str(), store::to_string(t.status.state),
                  t.status.detail.c_str());
  return 0;
}

}  // namespace rodperc::cli
