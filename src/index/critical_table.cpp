#include <algorithm>
#include <limits>
#include <utility>

#include "index/group_rows.hpp"

namespace rodperc::index::detail {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using K = Column::Kind;
}  // namespace

Table critical_table(const Table& groups, const IndexParams& p, std::vector<Unfitted>& unfitted) {
  Table t;
  t.name = "critical";
  t.description =
      "per (R, mu): critical trapping length L*_c and prefactor c from lambda/d_L = c/(L* - L*_c)";
  t.key_columns = {"R", "mu"};
  t.add("R", K::F64, "1", "size ratio");
  t.add("mu", K::F64, "1", "sliding friction coefficient (0: frictionless)");
  t.add("groups", K::I64, "1", "(R, L*) groups at this (R, mu)");
  t.add("points", K::I64, "1", "trapping and undecided groups with a lambda, fitted");
  t.add("Lstar_c", K::F64, "1", "critical trapping length L*_c");
  t.add("Lstar_c_err", K::F64, "1", "its standard error");
  t.add("c", K::F64, "1", "prefactor c");
  t.add("c_err", K::F64, "1", "its standard error");
  t.add("correlation", K::F64, "1", "correlation of c and L*_c");
  t.add("chi2_dof", K::F64, "1", "chi2 / dof (NaN: dof = 0)");
  t.add("Lstar_pass_max", K::F64, "1", "longest L* classified passing at this R");
  t.add("Lstar_trap_min", K::F64, "1", "shortest L* classified trapping at this R");
  t.add("reason", K::Str, "", "why L*_c is NaN");
  t.add("paper_points", K::I64, "1",
        "points of the paper's way: trapping groups on its L* grid with its lambda estimator");
  t.add("Lstar_c_paper", K::F64, "1",
        "L*_c the paper's way: lambda_paper on the grid 0.54..1, unweighted least squares");
  t.add("Lstar_c_paper_err", K::F64, "1", "its standard error (residual variance)");
  t.add("c_paper", K::F64, "1", "c the paper's way");
  t.add("c_paper_err", K::F64, "1", "its standard error");
  t.add("paper_reason", K::Str, "", "why L*_c the paper's way is NaN");
  t.add("Lstar_c_inst", K::F64, "1",
        "L*_c the paper's way with its instantaneous trap criterion (lambda_inst, its grid, "
        "unweighted)");
  t.add("Lstar_c_inst_err", K::F64, "1", "its standard error (residual variance)");
  t.add("c_inst", K::F64, "1", "c the same way");
  t.add("c_inst_err", K::F64, "1", "its standard error");
  t.add("nu", K::F64, "1", "free exponent of lambda/d_L = c/(L* - L*_c)^nu (the law: nu = 1)");
  t.add("nu_err", K::F64, "1", "its standard error");
  t.add("Lstar_c_nu", K::F64, "1", "L*_c of the free-exponent fit");
  t.add("Lstar_c_nu_err", K::F64, "1", "its standard error");
  t.add("c_nu", K::F64, "1", "c of the free-exponent fit");
  t.add("nu_chi2_dof", K::F64, "1", "chi2 / dof of the free-exponent fit");
  t.add("nu_reason", K::Str, "", "why nu is NaN");
  const Column* R = groups.find("R");
  const Column* MU = groups.find("mu");
  const Column* L = groups.find("Lstar");
  const Column* lam = groups.find("lambda_d_L");
  const Column* err = groups.find("lambda_err_d_L");
  const Column* pass = groups.find("passing");
  const Column* lam_p = groups.find("lambda_paper_d_L");
  const Column* lam_i = groups.find("lambda_inst_d_L");
  // (R, mu) keys in order of mu, then R: a frictionless store gives the table per R it had.
  std::vector<std::pair<double, double>> keys;  // (mu, R)
  for (std::size_t i = 0; i < groups.rows; ++i) {
    bool seen = false;
    for (const auto& [mu, r] : keys) seen = seen || (mu == MU->f[i] && r == R->f[i]);
    if (!seen) keys.emplace_back(MU->f[i], R->f[i]);
  }
  std::sort(keys.begin(), keys.end());
  t.resize(keys.size());
  std::vector<double> Rs;
  for (const auto& key : keys) Rs.push_back(key.second);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const double mu_k = keys[k].first;
    std::vector<double> x, y, e, xp, yp, xi, yi;
    double pass_max = kNaN, trap_min = kNaN;
    std::int64_t n = 0;
    for (std::size_t i = 0; i < groups.rows; ++i) {
      if (R->f[i] != Rs[k] || MU->f[i] != mu_k) continue;
      ++n;
      if (pass->i[i] == 1) pass_max = std::isnan(pass_max) ? L->f[i] : std::fmax(pass_max, L->f[i]);
      if (pass->i[i] == 0) trap_min = std::isnan(trap_min) ? L->f[i] : std::fmin(trap_min, L->f[i]);
      // Trapping and undecided points with a penetration length (an undecided one has a long
      // but measured lambda, with its error; leaving it out would bias L*_c towards the
      // trapping side). Passing points have none to fit.
      if (pass->i[i] != 1 && std::isfinite(lam->f[i])) {
        x.push_back(L->f[i]);
        y.push_back(lam->f[i]);
        e.push_back(err->f[i]);
      }
      if (pass->i[i] != 1 && on_paper_grid(L->f[i]) && std::isfinite(lam_p->f[i])) {
        xp.push_back(L->f[i]);
        yp.push_back(lam_p->f[i]);
      }
      if (pass->i[i] != 1 && on_paper_grid(L->f[i]) && std::isfinite(lam_i->f[i])) {
        xi.push_back(L->f[i]);
        yi.push_back(lam_i->f[i]);
      }
    }
    CriticalLengthFit f, fp, fi;
    CriticalPowerFit fn;
    if (Rs[k] <= p.R_t) {
      f.points = static_cast<int>(x.size());
      f.reason = "R = " + num(Rs[k]) + " <= R_t = " + num(p.R_t) +
                 ": spheres trap too, so every length traps and no critical length bounds a "
                 "passing regime";
      f.Lstar_c = f.Lstar_c_err = f.c = f.c_err = kNaN;
      fp.reason = fn.reason = fi.reason = f.reason;
    } else {
      f = fit_critical_length(x, y, e, p.critical);
      CriticalLengthParams unweighted = p.critical;
      unweighted.unweighted = true;
      fp = fit_critical_length(xp, yp, std::vector<double>(xp.size(), 1.0), unweighted);
      fi = fit_critical_length(xi, yi, std::vector<double>(xi.size(), 1.0), unweighted);
      fn = fit_critical_power(x, y, e, p.critical);
    }
    t.set_int("paper_points", k, static_cast<std::int64_t>(xp.size()));
    // L*_c and c of a fit into the columns of its suffix ("" for the index's own fit).
    const auto put = [&](const CriticalLengthFit& fit, const std::string& suffix) {
      if (!fit.ok) return false;
      t.set("Lstar_c" + suffix, k, fit.Lstar_c);
      t.set("Lstar_c" + suffix + "_err", k, fit.Lstar_c_err);
      t.set("c" + suffix, k, fit.c);
      t.set("c" + suffix + "_err", k, fit.c_err);
      return true;
    };
    if (!put(fp, "_paper")) t.set_str("paper_reason", k, fp.reason);
    put(fi, "_inst");
    if (fn.ok) {
      t.set("nu", k, fn.nu);
      t.set("nu_err", k, fn.nu_err);
      t.set("Lstar_c_nu", k, fn.Lstar_c);
      t.set("Lstar_c_nu_err", k, fn.Lstar_c_err);
      t.set("c_nu", k, fn.c);
      t.set("nu_chi2_dof", k, fn.dof > 0 ? fn.chi2 / fn.dof : kNaN);
    } else {
      t.set_str("nu_reason", k, fn.reason);
    }
    t.set("R", k, Rs[k]);
    t.set("mu", k, mu_k);
    t.set_int("groups", k, n);
    t.set_int("points", k, f.points);
    t.set("Lstar_pass_max", k, pass_max);
    t.set("Lstar_trap_min", k, trap_min);
    if (put(f, "")) {
      t.set("correlation", k, f.correlation);
      t.set("chi2_dof", k, f.dof > 0 ? f.chi2 / f.dof : kNaN);
    } else {
      t.set_str("reason", k, f.reason);
      const std::string key = "R=" + num(Rs[k]) + (mu_k != 0 ? " mu=" + num(mu_k) : "");
      unfitted.push_back(Unfitted{"critical", key, "L*_c", f.reason});
    }
  }
  return t;
}

}  // namespace rodperc::index::detail
