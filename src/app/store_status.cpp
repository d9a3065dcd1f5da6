#include "app/store_status.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "geometry/rod_geometry.hpp"
#include "store/store.hpp"
#include "sweep/manifest.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::app {

namespace {

void count(StateCounts& c, store::TaskState s) {
  switch (s) {
    case store::TaskState::Done:
      ++c.done;
      break;
    case store::TaskState::Pending:
      ++c.pending;
      break;
    case store::TaskState::Failed:
      ++c.failed;
      break;
    case store::TaskState::Corrupt:
      ++c.corrupt;
      break;
  }
}

// The tasks of `rows` not done, as a manifest of the sweep the store records.
std::size_t write_pending_manifest(store::StoreReader& r, const std::string& path,
                                   const std::vector<TaskStatusRow>& rows, OutputFile& out) {
  const std::string sweep = r.meta("sweep");
  if (sweep.empty())
    throw InputError("status: " + path + " records no sweep (a single-task store?)");
  const SweepSpec spec = SweepSpec::parse(sweep, path + ":/meta/sweep");
  const TaskTable full = expand(spec);
  const auto by_id = full.id_index();  // one look-up per row, not a scan of the table
  TaskTable pending;
  for (const TaskStatusRow& row : rows) {
    if (row.status.state == store::TaskState::Done) continue;
    const auto found = by_id.find(row.id);
    if (found == by_id.end())
      throw RuntimeFailure("status: task " + row.id + " of " + path + " is not in its sweep");
    pending.tasks.push_back(full.tasks[found->second]);
  }
  out.write(manifest_text(spec, pending));
  out.commit();
  return pending.tasks.size();
}

}  // namespace

StoreStatus store_status(const std::string& path, OutputFile* pending_manifest) {
  store::StoreReader r(path);
  const auto& info = r.info();
  const std::vector<store::TaskStatus> st = r.verify_all();
  const std::vector<std::int32_t> attempts = r.attempts();
  StoreStatus s;
  s.kind = info.kind;
  s.code_version = info.code_version;
  s.tasks.reserve(info.tasks.size());
  for (std::size_t i = 0; i < info.tasks.size(); ++i) {
    const auto& t = info.tasks[i];
    TaskStatusRow row;
    row.id = t.id;
    row.R = t.input.size_ratio;
    row.Lstar = Lstar_key(t.input.A, t.input.size_ratio);
    row.n = t.input.n;
    row.seed = t.input.seed;
    row.status = st[i];
    row.attempts = attempts.empty() ? 0 : attempts[i];
    row.rods = t.n_rods;
    if (st[i].state == store::TaskState::Done || st[i].state == store::TaskState::Failed) {
      row.rods_stored = st[i].state == store::TaskState::Done ? t.n_rods : 0;
    } else {
      const std::vector<char> ok = r.verify_rods(static_cast<int>(i));
      row.rods_stored = static_cast<int>(std::count(ok.begin(), ok.end(), 1));
      if (row.rods_stored > 0) {
        ++s.partial;
        s.partial_rods += t.n_rods;
        s.partial_stored += row.rods_stored;
      }
    }
    count(s.groups[{row.R, row.Lstar}], st[i].state);
    count(s.all, st[i].state);
    s.tasks.push_back(std::move(row));
  }
  if (pending_manifest)
    s.manifest_tasks = write_pending_manifest(r, path, s.tasks, *pending_manifest);
  return s;
}

}  // namespace rodperc::app
