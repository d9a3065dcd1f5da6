// rodperc status: per (R, L*) done / pending / failed / corrupt of a store, also while a sweep
// writes it; --pending-manifest writes the unfinished tasks as a manifest for resubmission.
#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "core/output_file.hpp"
#include "store/store.hpp"
#include "sweep/manifest.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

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
  store::StoreReader r(path);
  const auto& info = r.info();
  const std::vector<store::TaskStatus> st = r.verify_all();
  const std::vector<std::int32_t> attempts = r.attempts();
  struct Count {
    int done = 0, pending = 0, failed = 0, corrupt = 0;
  };
  std::map<std::pair<double, double>, Count> groups;
  Count all;
  // Tasks in blocks (docs/store_layout.md): the rods an unfinished task has stored already.
  std::vector<int> rods_stored(info.tasks.size(), 0);
  int partial = 0;
  std::int64_t partial_rods = 0, partial_stored = 0;
  for (std::size_t i = 0; i < info.tasks.size(); ++i) {
    if (st[i].state == store::TaskState::Done || st[i].state == store::TaskState::Failed) {
      rods_stored[i] = st[i].state == store::TaskState::Done ? info.tasks[i].n_rods : 0;
      continue;
    }
    const std::vector<char> ok = r.verify_rods(static_cast<int>(i));
    rods_stored[i] = static_cast<int>(std::count(ok.begin(), ok.end(), 1));
    if (rods_stored[i] > 0) {
      ++partial;
      partial_rods += info.tasks[i].n_rods;
      partial_stored += rods_stored[i];
    }
  }
  for (std::size_t i = 0; i < info.tasks.size(); ++i) {
    const auto& t = info.tasks[i];
    Count& c = groups[{t.input.size_ratio, Lstar_key(t.input.A, t.input.size_ratio)}];
    for (Count* k : {&c, &all}) {
      switch (st[i].state) {
        case store::TaskState::Done:
          ++k->done;
          break;
        case store::TaskState::Pending:
          ++k->pending;
          break;
        case store::TaskState::Failed:
          ++k->failed;
          break;
        case store::TaskState::Corrupt:
          ++k->corrupt;
          break;
      }
    }
  }
  if (a.has("--pending-manifest")) {
    const std::string sweep = r.meta("sweep");
    if (sweep.empty())
      throw InputError("status: " + path + " records no sweep (a single-task store?)");
    const SweepSpec spec = SweepSpec::parse(sweep, path + ":/meta/sweep");
    const TaskTable full = expand(spec);
    const auto by_id = full.id_index();  // one look-up per row, not a scan of the table
    TaskTable pending;
    for (std::size_t i = 0; i < info.tasks.size(); ++i) {
      if (st[i].state == store::TaskState::Done) continue;
      const auto found = by_id.find(info.tasks[i].id);
      const Task* t = found == by_id.end() ? nullptr : &full.tasks[found->second];
      if (!t)
        throw RuntimeFailure("status: task " + info.tasks[i].id + " of " + path +
                             " is not in its sweep");
      pending.tasks.push_back(*t);
    }
    manifest->write(manifest_text(spec, pending));
    manifest->commit();
    std::fprintf(stderr, "wrote %s: %zu tasks not done\n", a.str("--pending-manifest").c_str(),
                 pending.tasks.size());
  }
  if (a.has("--json")) {
    nlohmann::json j;
    j["store"] = path;
    j["kind"] = info.kind;
    j["code_version"] = info.code_version;
    j["total"] = info.tasks.size();
    j["done"] = all.done;
    j["pending"] = all.pending;
    j["failed"] = all.failed;
    j["corrupt"] = all.corrupt;
    j["partial"] = partial;  // unfinished tasks with some rods stored (blocks)
    j["partial_rods_stored"] = partial_stored;
    j["partial_rods"] = partial_rods;
    j["groups"] = nlohmann::json::array();
    for (const auto& [k, c] : groups)
      j["groups"].push_back({{"R", k.first},
                             {"Lstar", k.second},
                             {"done", c.done},
                             {"pending", c.pending},
                             {"failed", c.failed},
                             {"corrupt", c.corrupt}});
    j["tasks"] = nlohmann::json::array();
    for (std::size_t i = 0; i < info.tasks.size(); ++i) {
      const auto& t = info.tasks[i];
      j["tasks"].push_back({{"row", i},
                            {"id", t.id},
                            {"R", t.input.size_ratio},
                            {"Lstar", Lstar_key(t.input.A, t.input.size_ratio)},
                            {"n", t.input.n},
                            {"seed", t.input.seed},
                            {"state", store::to_string(st[i].state)},
                            {"attempts", attempts.empty() ? 0 : attempts[i]},
                            {"rods", t.n_rods},
                            {"rods_stored", rods_stored[i]},
                            {"detail", st[i].detail}});
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu tasks: %d done, %d pending, %d failed, %d corrupt\n", path.c_str(),
              info.tasks.size(), all.done, all.pending, all.failed, all.corrupt);
  if (partial > 0)
    std::printf(
        "%d unfinished tasks have %lld of their %lld rods stored (blocks; resume keeps them)\n",
        partial, static_cast<long long>(partial_stored), static_cast<long long>(partial_rods));
  std::printf("%8s %8s %6s %8s %7s %8s\n", "R", "L*", "done", "pending", "failed", "corrupt");
  for (const auto& [k, c] : groups)
    std::printf("%8g %8g %6d %8d %7d %8d\n", k.first, k.second, c.done, c.pending, c.failed,
                c.corrupt);
  for (std::size_t i = 0; i < info.tasks.size(); ++i)
    if (st[i].state == store::TaskState::Failed || st[i].state == store::TaskState::Corrupt)
      std::printf("  %s %s: %s\n", info.tasks[i].id.c_str(), store::to_string(st[i].state),
                  st[i].detail.c_str());
  return 0;
}

}  // namespace rodperc::cli
