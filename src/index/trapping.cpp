#include "index/trapping.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "index/lsq.hpp"

namespace rodperc::index {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}
}  // namespace

const char* to_string(Regime r) {
  switch (r) {
    case Regime::Trapping:
      return "trapping";
    case Regime::Passing:
      return "passing";
    default:
      return "undecided";
  }
}

double chi2_quantile_even(int k, double p) {
  if (k > 2000) {
    // Wilson-Hilferty: chi2_p(nu) = nu (1 - 2/(9 nu) + z_p sqrt(2/(9 nu)))^3, relative error
    // below 1e-4 at these degrees of freedom. z_p by bisection on the normal CDF.
    double lo = -40, hi = 40;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    const double z = 0.5 * (lo + hi), nu = 2.0 * k, a = 2.0 / (9.0 * nu);
    return nu * std::pow(1 - a + z * std::sqrt(a), 3);
  }
  // Gamma(k, 1) CDF at x: 1 - sum_{i<k} e^-x x^i / i!, each term in logs (no under- or overflow
  // for large k and x).
  auto cdf = [k](double x) {
    if (x <= 0) return 0.0;
    double sum = 0;
    const double lx = std::log(x);
    for (int i = 0; i < k; ++i) sum += std::exp(-x + i * lx - std::lgamma(i + 1.0));
    return 1 - sum;
  };
  double lo = 0, hi = std::max(1.0, 2.0 * k);
  while (cdf(hi) < p) hi *= 2;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return lo + hi;  // 2 x the Gamma quantile
}

RegimeCall classify_regime(const std::vector<double>& arrest, const std::vector<double>& free,
                           const RegimeParams& p) {
  RegimeCall out;
  if (arrest.empty() && free.empty()) {
    out.reason = "no rods";
    return out;
  }
  double S = 0, free_sum = 0, deepest = 0;
  for (double x : arrest) {
    const double d = std::isfinite(x) ? std::fmax(x, 0.0) : 0.0;
    S += d;
    deepest = std::fmax(deepest, d);
  }
  for (double x : free) {
    const double d = std::isfinite(x) ? std::fmax(x, 0.0) : 0.0;
    S += d;
    free_sum += d;
  }
  const int k = static_cast<int>(arrest.size());
  out.arrested = k;
  out.exposure_d_L = S;
  out.depth_percolated_d_L = free.empty() ? deepest : free_sum / static_cast<double>(free.size());
  const double a = 0.5 * (1 - p.confidence);
  out.lambda_lo_d_L = 2 * S / chi2_quantile_even(k + 1, 1 - a);
  out.lambda_hi_d_L = k == 0 ? INFINITY : 2 * S / chi2_quantile_even(k, a);
  const double ref = p.depth_multiple * out.depth_percolated_d_L;
  if (out.lambda_hi_d_L < ref)
    out.regime = Regime::Trapping;
  else if (out.lambda_lo_d_L > ref)
    out.regime = Regime::Passing;
  else
    out.regime = Regime::Undecided;
  return out;
}

double trapped_fraction_model(double depth_d_L, double lambda_d_L) {
  return 1.0 - std::exp(-std::fmax(depth_d_L, 0.0) / lambda_d_L);
}

std::vector<double> trapped_fraction_km(const std::vector<double>& trap,
                                        const std::vector<double>& free,
                                        const std::vector<double>& grid) {
  // Events sorted by depth; at equal depth traps before censorings (the censored rod was at risk).
  std::vector<std::pair<double, int>> ev;  // (depth, 1 = trap / 0 = censored)
  for (double x : trap)
    if (std::isfinite(x)) ev.emplace_back(std::fmax(x, 0.0), 1);
  for (double x : free) ev.emplace_back(std::isfinite(x) ? std::fmax(x, 0.0) : 0.0, 0);
  std::sort(ev.begin(), ev.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second > b.second;
  });
  std::vector<double> out(grid.size(), kNaN);
  if (ev.empty()) return out;
  std::vector<std::pair<double, double>> steps;  // (depth, S after it)
  double S = 1;
  std::size_t at_risk = ev.size();
  for (const auto& [d, kind] : ev) {
    if (kind == 1) {
      S *= 1.0 - 1.0 / static_cast<double>(at_risk);
      steps.emplace_back(d, S);
    }
    --at_risk;
  }
  for (std::size_t g = 0; g < grid.size(); ++g) {
    double s = 1;
    for (const auto& [d, v] : steps) {
      if (d > grid[g]) break;
      s = v;
    }
    out[g] = 1 - s;
  }
  return out;
}

PaperTrapLengthFit fit_trap_length_paper(const std::vector<double>& trap_depths_d_L, long n_rods,
                                         int min_trapped) {
  PaperTrapLengthFit out;
  out.lambda_d_L = out.lambda_err_d_L = kNaN;
  std::vector<double> D;
  for (double d : trap_depths_d_L)
    if (std::isfinite(d)) D.push_back(std::fmax(d, 0.0));  // above the surface counts at 0
  std::sort(D.begin(), D.end());
  out.points = static_cast<int>(D.size());
  if (out.points < std::max(2, min_trapped)) {
    out.reason = "too few trapped rods (" + std::to_string(out.points) + " < " +
                 std::to_string(std::max(2, min_trapped)) + ")";
    return out;
  }
  if (n_rods < static_cast<long>(D.size())) {
    out.reason = "fewer rods than trapped rods";
    return out;
  }
  const double N = static_cast<double>(n_rods);
  const std::size_t m = D.size();
  // The empirical curve at each trapped rod's depth, at the middle of its step.
  std::vector<double> F(m);
  for (std::size_t i = 0; i < m; ++i) F[i] = (static_cast<double>(i) + 0.5) / N;
  double mean = 0;
  for (double d : D) mean += d;
  mean /= static_cast<double>(m);
  if (!(mean > 0)) {
    out.reason = "every trapped rod at the surface";
    return out;
  }
  auto rf = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    Eigen::VectorXd r(static_cast<Eigen::Index>(m));
    for (std::size_t i = 0; i < m; ++i)
      r(static_cast<Eigen::Index>(i)) = F[i] - (1.0 - std::exp(-D[i] / q(0)));
    return r;
  };
  auto jf = [&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
    Eigen::MatrixXd J(static_cast<Eigen::Index>(m), 1);
    for (std::size_t i = 0; i < m; ++i)
      J(static_cast<Eigen::Index>(i), 0) = D[i] / (q(0) * q(0)) * std::exp(-D[i] / q(0));
    return J;
  };
  Eigen::VectorXd p0(1);
  p0(0) = mean;
  const LmResult fit =
      levenberg_marquardt(rf, jf, p0, [](const Eigen::VectorXd& q) { return q(0) > 0; });
  if (!fit.ok) {
    out.reason = "least-squares fit failed: " + fit.reason;
    return out;
  }
  const int dof = out.points - 1;
  out.lambda_d_L = fit.p(0);
  out.lambda_err_d_L = std::sqrt(fit.cov(0, 0) * fit.chi2 / dof);
  out.ok = std::isfinite(out.lambda_d_L) && std::isfinite(out.lambda_err_d_L);
  if (!out.ok) out.reason = "the fit's error is not finite";
  return out;
}

bool on_paper_grid(double Lstar) {
  for (double g : kPaperLstarGrid)
    if (std::fabs(Lstar - g) <= 0.006) return true;
  return false;
}

TrapLengthFit fit_trap_length(const std::vector<double>& trap_depths,
                              const std::vector<double>& free_depths, const TrapLengthParams& prm) {
  TrapLengthFit out;
  out.lambda_d_L = out.lambda_err_d_L = out.lambda_ml_d_L = out.lambda_ml_err_d_L = kNaN;
  const std::size_t N = trap_depths.size() + free_depths.size();
  if (N == 0) {
    out.reason = "no rods";
    return out;
  }
  std::vector<double> d, c;  // trap depths, censoring depths (both clamped at 0)
  for (double x : trap_depths)
    if (std::isfinite(x)) d.push_back(std::fmax(x, 0.0));
  for (double x : free_depths) c.push_back(std::isfinite(x) ? std::fmax(x, 0.0) : 0.0);
  std::sort(d.begin(), d.end());
  std::sort(c.begin(), c.end());
  if (d.empty()) {
    out.reason = "no rod trapped";
    return out;
  }
  double sum_all = 0;
  for (double x : d) sum_all += x;
  for (double x : c) sum_all += x;
  const double nt = static_cast<double>(d.size());
  out.lambda_ml_d_L = sum_all / nt;
  out.lambda_ml_err_d_L = out.lambda_ml_d_L / std::sqrt(nt);
  // Rods at risk at depth x: trapped or censored at a depth >= x.
  auto at_risk = [&](double x) {
    return static_cast<double>((d.end() - std::lower_bound(d.begin(), d.end(), x)) +
                               (c.end() - std::lower_bound(c.begin(), c.end(), x)));
  };
  double dmax = 0;
  for (double x : d)
    if (at_risk(x) >= std::max(1, prm.min_at_risk)) dmax = std::fmax(dmax, x);
  out.depth_max_d_L = dmax;
  const int k = static_cast<int>(std::upper_bound(d.begin(), d.end(), dmax) - d.begin());
  out.trapped_in_range = k;
  out.censored = static_cast<int>(std::upper_bound(c.begin(), c.end(), dmax) - c.begin());
  if (!(dmax > 0)) {
    const bool surface = !c.empty() && c.front() <= 0 && d.back() <= 0;
    out.reason =
        surface ? "censored at the surface: no depth range with rods at risk below z = 0"
                : "every trapped rod at the surface or too few rods at risk below it (lambda -> 0)";
    if (k < prm.min_trapped)
      out.reason = "too few trapped rods in the fitted range (" + std::to_string(k) + " < " +
                   std::to_string(prm.min_trapped) + ")";
    return out;
  }
  if (k < std::max(1, prm.min_trapped)) {
    out.reason = "too few trapped rods in the fitted range [0, " + num(dmax) + "] d_L (" +
                 std::to_string(k) + " < " + std::to_string(prm.min_trapped) + ")";
    return out;
  }
  const int m =
      std::clamp(k / 2, std::max(2, prm.min_points), std::max(prm.min_points, prm.max_points));
  const double w = dmax / m;
  // Cells [0, D_1], (D_1, D_2], ...: at risk at the start, trapped and censored inside.
  std::vector<double> nk, dk;
  for (int j = 1; j <= m; ++j) {
    const double lo = w * (j - 1), hi = j == m ? dmax : w * j;
    auto count = [&](const std::vector<double>& v) {
      const auto b0 = j == 1 ? v.begin() : std::upper_bound(v.begin(), v.end(), lo);
      const auto b1 = std::upper_bound(v.begin(), v.end(), hi * (1 + 1e-15));
      return static_cast<double>(b1 - b0);
    };
    const double risk =
        j == 1 ? static_cast<double>(N)
               : static_cast<double>((d.end() - std::upper_bound(d.begin(), d.end(), lo)) +
                                     (c.end() - std::upper_bound(c.begin(), c.end(), lo)));
    const double eff = risk - 0.5 * count(c);
    if (eff <= 0) continue;
    nk.push_back(eff);
    dk.push_back(count(d));
  }
  const int cells = static_cast<int>(nk.size());
  out.points = cells;
  if (cells < std::max(2, prm.min_points)) {
    out.reason = "too few depth cells with rods at risk (" + std::to_string(cells) + ")";
    return out;
  }
  double lam_ref = out.lambda_ml_d_L;
  LmResult fit;
  for (int outer = 0; outer < 60; ++outer) {
    const double qr = std::clamp(1 - std::exp(-w / lam_ref), 1e-12, 1 - 1e-12);
    Eigen::VectorXd sd(cells);
    for (int j = 0; j < cells; ++j) sd(j) = std::sqrt(std::fmax(nk[j] * qr * (1 - qr), 0.25));
    auto rf = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
      const double qq = 1 - std::exp(-w / q(0));
      Eigen::VectorXd r(cells);
      for (int j = 0; j < cells; ++j) r(j) = (dk[j] - nk[j] * qq) / sd(j);
      return r;
    };
    auto jf = [&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
      const double dq = -std::exp(-w / q(0)) * w / (q(0) * q(0));
      Eigen::MatrixXd J(cells, 1);
      for (int j = 0; j < cells; ++j) J(j, 0) = -nk[j] * dq / sd(j);
      return J;
    };
    auto valid = [](const Eigen::VectorXd& q) { return q(0) > 0 && std::isfinite(q(0)); };
    Eigen::VectorXd p0(1);
    p0(0) = lam_ref;
    fit = levenberg_marquardt(rf, jf, p0, valid);
    if (!fit.ok) break;
    const double change = std::fabs(fit.p(0) - lam_ref);
    lam_ref = fit.p(0);
    if (change <= 1e-10 * lam_ref) break;
  }
  if (!fit.ok) {
    out.reason = "least-squares fit failed: " + fit.reason;
    return out;
  }
  out.chi2 = fit.chi2;
  out.dof = cells - 1;
  const double scale = out.dof > 0 ? std::fmax(1.0, out.chi2 / out.dof) : 1.0;
  out.lambda_d_L = fit.p(0);
  out.lambda_err_d_L = std::sqrt(fit.cov(0, 0) * scale);
  out.ok = std::isfinite(out.lambda_d_L) && std::isfinite(out.lambda_err_d_L);
  if (!out.ok) {
    out.reason = "non-finite fit result";
    out.lambda_d_L = out.lambda_err_d_L = kNaN;
  }
  return out;
}

namespace {

// The (L*, lambda, sigma) points a critical-length fit uses: finite, lambda > 0, and (weighted)
// a finite positive error; unweighted fits give every point sigma = 1.
void critical_points(const std::vector<double>& Ls, const std::vector<double>& lams,
                     const std::vector<double>& errs, bool unweighted, std::vector<double>& L,
                     std::vector<double>& y, std::vector<double>& s) {
  for (std::size_t i = 0; i < Ls.size() && i < lams.size() && i < errs.size(); ++i) {
    if (std::isfinite(Ls[i]) && std::isfinite(lams[i]) && lams[i] > 0 &&
        (unweighted || (std::isfinite(errs[i]) && errs[i] > 0))) {
      L.push_back(Ls[i]);
      y.push_back(lams[i]);
      s.push_back(unweighted ? 1.0 : errs[i]);
    }
  }
}

}  // namespace

CriticalLengthFit fit_critical_length(const std::vector<double>& Ls,
                                      const std::vector<double>& lams,
                                      const std::vector<double>& errs,
                                      const CriticalLengthParams& prm) {
  CriticalLengthFit out;
  out.Lstar_c = out.Lstar_c_err = out.c = out.c_err = out.correlation = kNaN;
  std::vector<double> L, y, s;
  critical_points(Ls, lams, errs, prm.unweighted, L, y, s);
  out.points = static_cast<int>(L.size());
  const int need = std::max(2, prm.min_points);
  if (out.points < need) {
    out.reason = "too few trapping points with a penetration length (" +
                 std::to_string(out.points) + " < " + std::to_string(need) + ")";
    return out;
  }
  const double Lmin = *std::min_element(L.begin(), L.end());
  const double Lmax = *std::max_element(L.begin(), L.end());
  if (!(Lmax > Lmin)) {
    out.reason = "every point at the same L*";
    return out;
  }
  // Start: weighted straight line through 1/lambda = (L* - L*_c)/c.
  double Sw = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < L.size(); ++i) {
    const double yi = 1.0 / y[i], si = s[i] / (y[i] * y[i]), w = 1.0 / (si * si);
    Sw += w;
    Sx += w * L[i];
    Sy += w * yi;
    Sxx += w * L[i] * L[i];
    Sxy += w * L[i] * yi;
  }
  const double den = Sw * Sxx - Sx * Sx;
  const double b = den != 0 ? (Sw * Sxy - Sx * Sy) / den : 0;
  const double a = Sw != 0 ? (Sy - b * Sx) / Sw : 0;
  if (!(b > 0)) {
    out.reason = "lambda does not decrease with L* (no divergence at a critical length to fit)";
    return out;
  }
  Eigen::VectorXd p0(2);
  p0(0) = 1.0 / b;
  p0(1) = std::fmin(-a / b, Lmin - 0.05 * (Lmax - Lmin));
  const std::size_t n = L.size();
  auto rf = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    Eigen::VectorXd r(n);
    for (std::size_t i = 0; i < n; ++i) r(i) = (y[i] - q(0) / (L[i] - q(1))) / s[i];
    return r;
  };
  auto jf = [&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
    Eigen::MatrixXd J(n, 2);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = L[i] - q(1);
      J(i, 0) = -1.0 / x / s[i];
      J(i, 1) = -q(0) / (x * x) / s[i];
    }
    return J;
  };
  auto valid = [&](const Eigen::VectorXd& q) {
    return q(0) > 0 && q(1) < Lmin && std::isfinite(q(1));
  };
  const LmResult fit = levenberg_marquardt(rf, jf, p0, valid);
  if (!fit.ok) {
    out.reason = "least-squares fit failed: " + fit.reason;
    return out;
  }
  out.chi2 = fit.chi2;
  out.dof = out.points - 2;
  const double scale = out.dof <= 0     ? 1.0
                       : prm.unweighted ? out.chi2 / out.dof
                                        : std::fmax(1.0, out.chi2 / out.dof);
  out.c = fit.p(0);
  out.Lstar_c = fit.p(1);
  out.c_err = std::sqrt(fit.cov(0, 0) * scale);
  out.Lstar_c_err = std::sqrt(fit.cov(1, 1) * scale);
  out.correlation = fit.cov(0, 1) / std::sqrt(fit.cov(0, 0) * fit.cov(1, 1));
  out.ok = std::isfinite(out.c_err) && std::isfinite(out.Lstar_c_err);
  if (!out.ok) {
    out.reason = "non-finite covariance";
    out.Lstar_c = out.Lstar_c_err = out.c = out.c_err = kNaN;
  }
  return out;
}

CriticalPowerFit fit_critical_power(const std::vector<double>& Ls, const std::vector<double>& lams,
                                    const std::vector<double>& errs,
                                    const CriticalLengthParams& prm) {
  CriticalPowerFit out;
  out.Lstar_c = out.Lstar_c_err = out.c = out.c_err = out.nu = out.nu_err = kNaN;
  CriticalLengthParams p1 = prm;
  p1.min_points = std::max(prm.min_points, 4);  // 3 parameters + 1 degree of freedom
  const CriticalLengthFit start = fit_critical_length(Ls, lams, errs, p1);
  out.points = start.points;
  if (!start.ok) {
    out.reason = "no exponent-1 fit to start from: " + start.reason;
    return out;
  }
  std::vector<double> L, y, s;
  critical_points(Ls, lams, errs, false, L, y, s);
  const double Lmin = *std::min_element(L.begin(), L.end());
  const std::size_t n = L.size();
  // Parameters (c, L*_c, nu).
  auto rf = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    Eigen::VectorXd r(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i)
      r(static_cast<Eigen::Index>(i)) = (y[i] - q(0) * std::pow(L[i] - q(1), -q(2))) / s[i];
    return r;
  };
  auto jf = [&](const Eigen::VectorXd& q) -> Eigen::MatrixXd {
    Eigen::MatrixXd J(static_cast<Eigen::Index>(n), 3);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = L[i] - q(1), m = std::pow(x, -q(2));
      const auto k = static_cast<Eigen::Index>(i);
      J(k, 0) = -m / s[i];
      J(k, 1) = -q(0) * q(2) * m / x / s[i];
      J(k, 2) = q(0) * m * std::log(x) / s[i];
    }
    return J;
  };
  auto valid = [&](const Eigen::VectorXd& q) {
    return q(0) > 0 && q(1) < Lmin && q(2) > 0.05 && q(2) < 20 && std::isfinite(q(1));
  };
  Eigen::VectorXd p0(3);
  p0 << start.c, start.Lstar_c, 1.0;
  const LmResult fit = levenberg_marquardt(rf, jf, p0, valid);
  if (!fit.ok) {
    out.reason = "least-squares fit failed: " + fit.reason;
    return out;
  }
  out.chi2 = fit.chi2;
  out.dof = out.points - 3;
  const double scale = out.dof > 0 ? std::fmax(1.0, out.chi2 / out.dof) : 1.0;
  out.c = fit.p(0);
  out.Lstar_c = fit.p(1);
  out.nu = fit.p(2);
  out.c_err = std::sqrt(fit.cov(0, 0) * scale);
  out.Lstar_c_err = std::sqrt(fit.cov(1, 1) * scale);
  out.nu_err = std::sqrt(fit.cov(2, 2) * scale);
  out.ok = std::isfinite(out.c_err) && std::isfinite(out.Lstar_c_err) && std::isfinite(out.nu_err);
  if (!out.ok) out.reason = "the fit's covariance is singular";
  return out;
}

}  // namespace rodperc::index
