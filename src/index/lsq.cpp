#include "index/lsq.hpp"

#include <cmath>

namespace rodperc::index {

LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& rf,
                             const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& jf,
                             const Eigen::VectorXd& p0,
                             const std::function<bool(const Eigen::VectorXd&)>& valid,
                             const LmOptions& opt) {
  LmResult out;
  Eigen::VectorXd p = p0;
  if (valid && !valid(p)) {
    out.reason = "starting point outside the model's domain";
    return out;
  }
  Eigen::VectorXd r = rf(p);
  out.residuals = static_cast<int>(r.size());
  if (r.size() < p.size()) {
    out.reason = "fewer residuals than parameters";
    return out;
  }
  if (!r.allFinite()) {
    out.reason = "non-finite residuals at the starting point";
    return out;
  }
  double chi2 = r.squaredNorm();
  double lam = opt.initial_lambda;
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    const Eigen::MatrixXd J = jf(p);
    if (!J.allFinite()) {
      out.reason = "non-finite Jacobian";
      return out;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    bool converged = false;
    for (int tries = 0; tries < 40; ++tries) {
      Eigen::MatrixXd A = JtJ;
      for (Eigen::Index k = 0; k < A.rows(); ++k) A(k, k) += lam * std::fmax(JtJ(k, k), 1e-300);
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      if (!step.allFinite()) {
        lam *= 10;
        continue;
      }
      const Eigen::VectorXd pn = p + step;
      if (valid && !valid(pn)) {
        lam *= 10;
        continue;
      }
      const Eigen::VectorXd rn = rf(pn);
      const double chi2n = rn.allFinite() ? rn.squaredNorm() : INFINITY;
      if (chi2n <= chi2) {
        const double dchi = chi2 - chi2n;
        const double dp = step.norm() / std::fmax(pn.norm(), 1e-300);
        p = pn;
        r = rn;
        chi2 = chi2n;
        lam = std::fmax(lam / 10, 1e-15);
        improved = true;
        converged = dchi <= opt.tolerance * std::fmax(chi2, 1e-300) || dp <= opt.tolerance;
        break;
      }
      lam *= 10;
    }
    if (!improved || converged) break;  // no downhill step left: at the minimum
  }
  out.iterations = it;
  const Eigen::MatrixXd J = jf(p);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
  if (!lu.isInvertible()) {
    out.reason = "singular normal matrix at the minimum (parameters not determined by the data)";
    out.p = p;
    out.chi2 = chi2;
    return out;
  }
  out.ok = true;
  out.p = p;
  out.cov = lu.inverse();
  out.chi2 = chi2;
  return out;
}

}  // namespace rodperc::index
