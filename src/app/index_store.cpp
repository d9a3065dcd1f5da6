#include "app/index_store.hpp"

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/output_file.hpp"
#include "core/parameter_table.hpp"
#include "core/table.hpp"
#include "geometry/rod_geometry.hpp"
#include "index/index_parameters.hpp"
#include "store/hdf5_output.hpp"
#include "store/index_io.hpp"
#include "store/store.hpp"
#include "store/store_lock.hpp"

namespace rodperc::app {

namespace {

store::IndexSummary index_summary(const index::StoreIndex& idx) {
  store::IndexSummary s;
  s.index_version = index::kIndexVersion;
  s.tasks_used = idx.tasks_used;
  s.tasks_excluded = idx.tasks_excluded;
  s.unfitted = static_cast<std::int64_t>(idx.unfitted.size());
  s.R_p = idx.params.R_p;
  return s;
}

// --csv DIR: created up front, so that an unwritable folder fails before anything is computed.
// Its files go through the output gate (an existing one only with --force).
void check_csv_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::is_symlink(dir, ec))
    throw InputError("index: --csv '" + dir.string() +
                     "' is a symbolic link: rodperc never writes through one (give the real "
                     "folder)");
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("index: --csv " + dir.string() + ": cannot create the folder" +
                     (ec ? ": " + ec.message() : ""));
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError("index: --csv " + dir.string() + ": the folder is not writable");
}

// The CSV files of the index, by name.
std::vector<std::pair<std::string, std::string>> csv_files(const index::StoreIndex& idx) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const Table& t : idx.tables) {
    std::ostringstream os;
    write_csv(t, os);
    out.emplace_back(t.name + ".csv", os.str());
    for (const std::string& fam : families(t)) {
      std::ostringstream f;
      write_csv_family(t, fam, f);
      out.emplace_back(t.name + "_" + fam + ".csv", f.str());
    }
  }
  return out;
}

}  // namespace

IndexOutcome index_store(const IndexRequest& req) {
  const std::string& path = req.store_path;
  const index::IndexParams& prm = req.params;
  const bool to_file = !req.out_path.empty();
  // Every output is checked before anything is computed or written.
  const OutputRequest out_req{req.out_path, "index", "--out", req.force, {path}, {}};
  if (to_file) store::Hdf5Output probe(out_req);
  if (!to_file) {
    const std::string who = store::StoreLock::holder(path);
    if (!who.empty())
      throw RuntimeFailure(
          "index: store '" + path + "' is being written by " + who +
          ": index it after that ends, or into its own file with --partial --out FILE");
  }
  if (!req.csv_dir.empty()) check_csv_dir(req.csv_dir);
  std::vector<index::IndexTask> tasks;
  IndexOutcome o;
  int& pending = o.pending;
  int& corrupt = o.corrupt;
  int& failed = o.failed;
  index::StoreIndex& idx = o.index;
  store::IndexAttributes attrs;
  {
    store::StoreReader rd(path);  // closed at the end of this block, before the index is written
    const store::StoreInfo& info = rd.info();
    const std::vector<store::TaskStatus> st = rd.verify_all();
    for (std::size_t row = 0; row < info.tasks.size(); ++row) {
      const store::TaskLayout& t = info.tasks[row];
      index::IndexTask it;
      it.row = static_cast<int>(row);
      it.id = t.id;
      it.state = store::to_string(st[row].state);
      it.detail = st[row].detail;
      it.R = t.input.size_ratio;
      it.Lstar = t.Lstar;  // the stored key: /index joins /tasks on it
      it.n = t.input.n;
      it.mu = t.input.run.mu;
      pending += st[row].state == store::TaskState::Pending;
      corrupt += st[row].state == store::TaskState::Corrupt;
      failed += st[row].state == store::TaskState::Failed;
      tasks.push_back(it);
    }
    // The index pools tasks over seeds within (R, L*, n, mu); tasks of two contact laws are two
    // physics and must never share a group: one law per indexed store.
    for (const store::TaskLayout& t : info.tasks)
      if (t.input.run.contact != info.tasks.front().input.run.contact)
        throw InputError("index: " + path +
                         " holds tasks of both contact laws (hooke and hertz; /tasks/contact), "
                         "which the index would pool: index each law's tasks in a store of "
                         "their own");
    if (!info.tasks.empty())
      attrs.text["contact"] =
          info.tasks.front().input.run.contact == ContactModel::Hertz ? "hertz" : "hooke";
    if ((pending || corrupt) && !req.partial)
      throw InputError(
          "index: " + path + " has " + std::to_string(pending + corrupt) + " unfinished tasks (" +
          std::to_string(pending) + " pending, " + std::to_string(corrupt) +
          " corrupt): a sweep may still be writing it. Index it after the sweep has ended (rodperc "
          "status " +
          path +
          "), or pass --partial to index the finished tasks (with --out FILE while a sweep runs)");
    idx = index::build_index(
        tasks,
        [&](const index::IndexTask& t) {
          TaskResult r = rd.read_task(t.row);
          // The index reads the z trajectories only.
          std::vector<float>().swap(r.traj_theta_deg);
          std::vector<float>().swap(r.traj_vz_V);
          return r;
        },
        prm);
    if (idx.tasks_used == 0)
      throw InputError("index: " + path + " has no finished task to index (" +
                       std::to_string(failed) + " failed, " + std::to_string(pending) +
                       " pending, " + std::to_string(corrupt) + " corrupt)");
    attrs.text["store_code_version"] = info.code_version;
    attrs.text["store_kind"] = info.kind;
  }
  // Every parameter of the table, under its name; R_p is written with the index's summary.
  for (const auto& p : index::index_parameters())
    if (std::string(p.name) != "R_p") attrs.numbers[p.name] = param_value(p, prm);
  // The CSV files' rules are checked before the store's /index is replaced.
  std::vector<std::pair<std::string, std::string>> csv;
  const auto csv_request = [&](const std::string& name) {
    return OutputRequest{(std::filesystem::path(req.csv_dir) / name).string(),
                         "index",
                         "--csv",
                         req.force,
                         {path},
                         {}};
  };
  if (!req.csv_dir.empty()) {
    csv = csv_files(idx);
    for (const auto& [name, text] : csv) OutputFile probe(csv_request(name));
  }
  if (to_file)
    store::write_index_file(out_req, path, idx.tables, index_summary(idx), attrs);
  else
    store::write_index(path, idx.tables, index_summary(idx), attrs);
  for (const auto& [name, text] : csv) write_output_text(csv_request(name), text);
  return o;
}

}  // namespace rodperc::app
