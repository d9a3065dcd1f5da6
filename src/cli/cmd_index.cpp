// rodperc index: the derived results of docs/physics.md section 8 into the store's /index group
// (docs/index.md), optionally as CSV. Serial, after the sweep; re-runnable.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "app/index_store.hpp"
#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "cli/parameter_options.hpp"
#include "core/table.hpp"
#include "index/index_parameters.hpp"

namespace rodperc::cli {

namespace {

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
  const Table* g = idx.find("groups");
  const Table* c = idx.find("critical");
  auto col = [](const Table* t, const char* n) { return t->find(n); };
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
  app::IndexRequest req;
  req.store_path = path;
  req.params = prm;
  req.out_path = a.str("--out", "");
  req.csv_dir = a.str("--csv", "");
  req.force = a.has("--force");
  req.partial = a.has("--partial");
  const app::IndexOutcome o = app::index_store(req);
  const index::StoreIndex& idx = o.index;
  const bool to_file = a.has("--out");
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
      path.c_str(), idx.tasks_used, idx.tasks_excluded, o.failed, o.pending, o.corrupt,
      idx.find("groups")->rows, idx.unfitted.size(),
      ((to_file ? ", written to " + a.str("--out") : std::string()) +
       (a.has("--csv") ? ", CSV in " + a.str("--csv") : std::string()))
          .c_str());
  return 0;
}

}  // namespace rodperc::cli
