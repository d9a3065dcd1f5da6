// rodperc index: the derived results of docs/physics.md section 8 into the store's /index group
// (docs/index.md), optionally as CSV. Serial, after the sweep; re-runnable.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/parameter_options.hpp"
#include "core/output_file.hpp"
#include "index/campaign_index.hpp"
#include "index/index_parameters.hpp"
#include "store/hdf5_output.hpp"
#include "store/index_io.hpp"
#include "store/store.hpp"
#include "store/store_lock.hpp"
#include "sweep/sweep_spec.hpp"

namespace rodperc::cli {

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

std::string f(double x, const char* fmt = "%.3f") {
  if (!std::isfinite(x)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, fmt, x);
  return b;
}

std::string pm(double x, double e, const char* fmt = "%.3f") {
  if (!std::isfinite(x)) return "-";
  if (!std::isfinite(e)) return f(x, fmt);
  return f(x, fmt) + "+-" + f(e, fmt);
}

void print_tables(const index::StoreIndex& idx) {
  const index::Table* g = idx.find("groups");
  const index::Table* c = idx.find("critical");
  auto col = [](const index::Table* t, const char* n) { return t->find(n); };
  std::printf(
      "per (R, L*), pooled over seeds, at the paper's n when present (lengths d_L, velocities V = "
      "sqrt(g d_L)):\n");
  std::printf("%6s %6s %6s %5s %5s %6s %5s %7s %-9s %15s %15s %15s %14s %15s %6s %6s\n", "R", "L*",
              "A", "tasks", "rods", "arrest", "caged", "f_arr", "regime", "lambda", "v_p",
              "v_p/sqrt(R-Rp)", "s_d", "Krot/Ktra", "<Z>", "Z_trap");
  for (std::size_t i = 0; i < g->rows; ++i) {
    auto F = [&](const char* n) { return col(g, n)->f[i]; };
    auto I = [&](const char* n) { return col(g, n)->i[i]; };
    std::printf(
        "%6.3g %6.3g %6.3g %5lld %5lld %6lld %5lld %7s %-9s %15s %15s %15s %14s %15s %6s %6s\n",
        F("R"), F("Lstar"), F("A"), static_cast<long long>(I("tasks")),
        static_cast<long long>(I("rods")), static_cast<long long>(I("arrested")),
        static_cast<long long>(I("caged")), f(F("arrested_fraction")).c_str(),
        col(g, "regime")->s[i].c_str(), pm(F("lambda_d_L"), F("lambda_err_d_L"), "%.2f").c_str(),
        pm(F("vp_V"), F("vp_err_V"), "%.4f").c_str(),
        pm(F("vp_collapsed"), F("vp_collapsed_err"), "%.4f").c_str(),
        pm(F("s_d_d_L"), F("s_d_err_d_L"), "%.2f").c_str(),
        pm(F("Krot_over_Ktra"), F("Krot_over_Ktra_err"), "%.3f").c_str(),
        f(F("Z_mean_in_contact"), "%.2f").c_str(), f(F("Z_trap_mean"), "%.2f").c_str());
  }
  std::printf("\nper R: lambda/d_L = c / (L* - L*_c) over the trapping (R, L*):\n");
  std::printf("%6s %6s %15s %15s %9s %9s %9s\n", "R", "points", "L*_c", "c", "chi2/dof", "pass_max",
              "trap_min");
  for (std::size_t i = 0; i < c->rows; ++i) {
    auto F = [&](const char* n) { return col(c, n)->f[i]; };
    std::printf("%6.3g %6lld %15s %15s %9s %9s %9s\n", F("R"),
                static_cast<long long>(col(c, "points")->i[i]),
                pm(F("Lstar_c"), F("Lstar_c_err")).c_str(), pm(F("c"), F("c_err")).c_str(),
                f(F("chi2_dof"), "%.2f").c_str(), f(F("Lstar_pass_max"), "%.3g").c_str(),
                f(F("Lstar_trap_min"), "%.3g").c_str());
  }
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
  for (const index::Table& t : idx.tables) {
    std::ostringstream os;
    index::write_csv(t, os);
    out.emplace_back(t.name + ".csv", os.str());
    for (const std::string& fam : index::families(t)) {
      std::ostringstream f;
      index::write_csv_family(t, fam, f);
      out.emplace_back(t.name + "_" + fam + ".csv", f.str());
    }
  }
  return out;
}

}  // namespace

int cmd_index(const std::vector<std::string>& argv) {
  Args a(
      "index",
      "rodperc index FILE [--out INDEX.h5] [--csv DIR] [--partial] [--R-p R] [--vp-* ...] "
      "[--regime-multiple M] [--stop-* ...] [--quiet]",
      "Computes the derived results of a store (docs/physics.md section 8; definitions and layout "
      "in\n"
      "docs/index.md) and writes them into its /index group, replacing a previous index:\n"
      "per task, per (R, L*, n) and per (R, L*) pooled over seeds: trapped, arrested (trapped or\n"
      "caged) and unpaused counts, penetration length lambda (GLS fit of N_trap/N = 1 - "
      "exp(z/lambda)\n"
      "with arrested rods at their arrest depth) with its error, the regime (passing, trapping or\n"
      "undecided: lambda's exact 95% interval against M times the depth percolated), percolation\n"
      "velocity v_p (V = sqrt(g d_L); each rod until its arrest) with a jackknife error,\n"
      "v_p/sqrt(R - R_p), <Z> and K_rot/K_tra of percolating rods, Z and distinct bed spheres of\n"
      "arrested rods, orientation and contact distributions, the stopping distance s_d (speed of "
      "the\n"
      "mean trajectory aligned at the arrest; a model fit as s_d_model); per R: L*_c and c of\n"
      "lambda/d_L = c/(L* - L*_c) over the trapping L*. A quantity that cannot be computed is NaN\n"
      "with its reason (listed at the end). Only /index is written, serially; run it after the "
      "sweep.\n"
      "While a sweep writes the store (it holds FILE.lock) the store is refused; --out writes the\n"
      "index into a file of its own instead and only reads the store (with --partial: during a "
      "sweep).");
  a.positional("FILE", "store written by rodperc sweep or rodperc run")
      .option("--csv", "DIR", "also write every table as CSV into DIR (created)")
      .option("--out", "FILE",
              "write the /index group into FILE (a new HDF5 file) instead of the store")
      .flag("--force",
            "replace an existing --out file or earlier CSV files in --csv DIR (never a campaign "
            "store, nor FILE)")
      .flag("--verbose", "list every quantity that could not be computed, with its reason")
      .flag("--partial", "index the finished tasks of a store that has pending or corrupt ones")
      .flag("--quiet", "print only the summary line");
  // The index parameters with an option: names, defaults and ranges from their table.
  add_parameter_options(a, index::index_parameters());
  if (!a.parse(argv)) return 0;
  const std::string path = a.str("FILE");
  index::IndexParams prm;
  read_parameter_options(a, index::index_parameters(), prm);
  try {
    index::validate_index_params(prm);
  } catch (const InputError& e) {
    a.fail(e.what());
  }
  const bool to_file = a.has("--out");
  // Every output is checked before anything is computed or written.
  const OutputRequest out_req{a.str("--out", ""), "index", "--out", a.has("--force"), {path}, {}};
  if (to_file) store::Hdf5Output probe(out_req);
  if (!to_file) {
    const std::string who = store::StoreLock::holder(path);
    if (!who.empty())
      throw RuntimeFailure(
          "index: store '" + path + "' is being written by " + who +
          ": index it after that ends, or into its own file with --partial --out FILE");
  }
  if (a.has("--csv")) check_csv_dir(a.str("--csv"));
  std::vector<index::IndexTask> tasks;
  int pending = 0, corrupt = 0, failed = 0;
  index::StoreIndex idx;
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
      it.Lstar = Lstar_key(t.input.A, t.input.size_ratio);
      it.n = t.input.n;
      it.mu = t.input.run.mu;
      pending += st[row].state == store::TaskState::Pending;
      corrupt += st[row].state == store::TaskState::Corrupt;
      failed += st[row].state == store::TaskState::Failed;
      tasks.push_back(it);
    }
    if ((pending || corrupt) && !a.has("--partial"))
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
    return OutputRequest{(std::filesystem::path(a.str("--csv")) / name).string(),
                         "index",
                         "--csv",
                         a.has("--force"),
                         {path},
                         {}};
  };
  if (a.has("--csv")) {
    csv = csv_files(idx);
    for (const auto& [name, text] : csv) OutputFile probe(csv_request(name));
  }
  if (to_file)
    store::write_index_file(out_req, path, idx.tables, index_summary(idx), attrs);
  else
    store::write_index(path, idx.tables, index_summary(idx), attrs);
  for (const auto& [name, text] : csv) write_output_text(csv_request(name), text);
  if (!a.has("--quiet")) {
    print_tables(idx);
    // A normal store leaves many quantities undefined (no lambda where nothing traps, no v_p
    // where everything traps at once): one line counts them by quantity, --verbose lists them.
    std::map<std::string, int> by_quantity;
    std::size_t main_misses = 0;
    for (const auto& u : idx.unfitted)
      if (u.table == "groups" || u.table == "critical") {
        ++main_misses;
        ++by_quantity[u.quantity];
      }
    if (main_misses > 0) {
      std::string counts;
      for (const auto& [q, k] : by_quantity)
        counts += (counts.empty() ? "" : ", ") + q + " " + std::to_string(k);
      std::printf(
          "\nnot computed (NaN) in groups and critical: %s (%s; reasons in the "
          "<quantity>_reason columns and /index/unfitted)\n",
          counts.c_str(), a.has("--verbose") ? "below" : "--verbose lists them");
    }
    if (a.has("--verbose")) {
      for (const auto& u : idx.unfitted)
        if (u.table == "groups" || u.table == "critical")
          std::printf("  %s %s: %s: %s\n", u.table.c_str(), u.key.c_str(), u.quantity.c_str(),
                      u.reason.c_str());
      if (idx.unfitted.size() > main_misses)
        std::printf("  and %zu in the groups_n and tasks tables (/index/unfitted)\n",
                    idx.unfitted.size() - main_misses);
    }
  }
  std::printf(
      "index: %s: %d tasks indexed, %d left out (%d failed, %d pending, %d corrupt), %zu groups, "
      "%zu quantities "
      "not computed%s\n",
      path.c_str(), idx.tasks_used, idx.tasks_excluded, failed, pending, corrupt,
      idx.find("groups")->rows, idx.unfitted.size(),
      ((to_file ? ", written to " + a.str("--out") : std::string()) +
       (a.has("--csv") ? ", CSV in " + a.str("--csv") : std::string()))
          .c_str());
  return 0;
}

}  // namespace rodperc::cli
