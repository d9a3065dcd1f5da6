#pragma once
// A small Levenberg-Marquardt least-squares solver (Eigen) for the index fits.
//
// Minimises chi2(p) = |r(p)|^2 where r are *whitened* residuals (already divided by their
// standard deviations, or multiplied by the inverse Cholesky factor of their covariance), so
// that at the minimum the parameter covariance is (J^T J)^-1 with J = dr/dp. The caller
// decides whether to scale it by chi2/dof (an unknown overall noise level).
// Physics-free, no HDF5, no MPI.
#include <Eigen/Dense>
#include <functional>
#include <string>

namespace rodperc::index {

struct LmOptions {
  int max_iterations = 200;
  double tolerance = 1e-12;      // relative change of chi2 and of the step that ends the search
  double initial_lambda = 1e-3;  // damping
};

struct LmResult {
  bool ok = false;
  std::string reason;   // why it failed (ok == false)
  Eigen::VectorXd p;    // best parameters
  Eigen::MatrixXd cov;  // (J^T J)^-1 at p (unscaled)
  double chi2 = 0;      // |r(p)|^2
  int residuals = 0;    // length of r
  int iterations = 0;
};

// r(p): whitened residuals; jac(p): their Jacobian (rows = residuals, cols = parameters);
// valid(p): false for parameters outside the model's domain (a step there is rejected and the
// damping raised). Never throws for a bad fit: ok = false with a reason.
LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
                             const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& jac,
                             const Eigen::VectorXd& p0,
                             const std::function<bool(const Eigen::VectorXd&)>& valid = {},
                             const LmOptions& opt = {});

}  // namespace rodperc::index
