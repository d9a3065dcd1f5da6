#pragma once
// Trapping fits of docs/physics.md section 8 (docs/index.md gives the definitions in full).
//
// Penetration length lambda: with depth D = -z >= 0, the paper's trapped fraction above depth D
// is F_N(D) = N_trap(D) / N (N: every rod of the ensemble) and its model is
// F(D) = 1 - exp(-D / lambda), the paper's N_trap/N = 1 - exp(z/lambda).
//
// Rods still free at the end of the run are censored: they were not trapped above the depth
// they reached (their final depth), and nothing is known below it. Some of them are far down
// and still falling; others rock in a cage near the surface without ever meeting the trap
// criterion. N_trap(D)/N treats both as "never trapping", which bends the curve below the model
// and biases lambda; a single censoring depth for all of them would throw away the deep part
// of the curve. So the cumulative trapped fraction is estimated with each rod censored at its
// own depth (Kaplan-Meier), and the fit is done on its increments: the depth range
// [0, D_max] is cut into m equal cells (D_max: the deepest trap depth at which at least
// min_at_risk rods are still at risk), and in cell k, of the n_k rods that reached it
// (n_k' = n_k - c_k / 2 with the c_k rods censored inside it, the actuarial convention),
// d_k trap. For the model the trapping probability of a cell of width w is
// q = 1 - exp(-w / lambda), and d_k ~ Binomial(n_k', q) independently in every cell (the
// multinomial of the cumulative curve factorises into these conditional binomials), so the
// least-squares fit of the cumulative fraction with its full covariance is the weighted
// least-squares fit of d_k with weights 1 / (n_k' q (1 - q)), q evaluated at the fit and
// iterated to self-consistency. Levenberg-Marquardt, error from (J^T W J)^-1, scaled by
// chi2/dof when above 1. Without censoring above D_max, n_k' = N - N_trap(D_{k-1}) and the
// Kaplan-Meier fraction is exactly N_trap/N. (An unweighted fit of the correlated points of
// N_trap/N would state an error too small by about sqrt(m).)
// Rods trapped above the surface (D < 0: resting on the top spheres) count at D = 0.
//
// Critical length: over the points (L*_i, lambda_i +- sigma_i) of one R, the weighted
// least-squares fit of lambda/d_L = c / (L* - L*_c), with L*_c kept below the smallest L*.
#include <string>
#include <vector>

namespace rodperc::index {

struct TrapLengthParams {
  int min_trapped = 5;  // trapped rods in the fitted range needed for a fit
  int min_points = 4;   // depth cells
  int max_points = 40;
  int min_at_risk = 10;  // the fitted range ends where fewer rods are still at risk
};

struct TrapLengthFit {
  bool ok = false;
  std::string reason;         // why there is no fit (ok == false; lambda is NaN)
  double lambda_d_L = 0;      // NaN when !ok
  double lambda_err_d_L = 0;  // standard error (covariance, scaled by chi2/dof if > 1)
  double chi2 = 0;
  int dof = 0;
  int points = 0;            // depth cells used
  int trapped_in_range = 0;  // trapped rods with D <= depth_max
  int censored = 0;          // free rods censored above depth_max
  double depth_max_d_L = 0;  // end of the fitted range
  // Maximum-likelihood estimate of the same exponential with every free rod censored at its
  // depth, a check: lambda_ml = (sum of the trap depths + sum of the free rods' depths) /
  // N_trap, error lambda_ml / sqrt(N_trap).
  double lambda_ml_d_L = 0;
  double lambda_ml_err_d_L = 0;
};

// Kaplan-Meier estimate of the trapped fraction above each depth of `grid` (free rods censored
// at their depth; depths below 0 count at 0). Without censoring it is N_trap(D)/N.
std::vector<double> trapped_fraction_km(const std::vector<double>& trap_depths_d_L,
                                        const std::vector<double>& free_depths_d_L,
                                        const std::vector<double>& grid_d_L);

// trap_depths_d_L: depths of the trapped rods; free_depths_d_L: the deepest depth reached by
// each rod not trapped (its final depth; unwrapped). n_total = trapped + free.
TrapLengthFit fit_trap_length(const std::vector<double>& trap_depths_d_L,
                              const std::vector<double>& free_depths_d_L,
                              const TrapLengthParams& p = {});

// The model, for plotting and tests.
double trapped_fraction_model(double depth_d_L, double lambda_d_L);

// The paper's own estimator, literally: the fraction N_trap(D)/N of all N rods of the run that
// are trapped above depth D at its end (a rod free at the end never counts, wherever it is),
// fitted with 1 - exp(-D/lambda) by unweighted least squares at the depths of the trapped rods
// (the steps of the empirical curve, each at the midpoint of its step). Where every rod traps it
// estimates the same lambda as fit_trap_length; where some are still free the curve saturates
// below 1 and the fit lengthens lambda, wherever the free rods are (caged near the surface or
// percolating far below): the bias the censored fit removes. The error is the unweighted
// fit's, from the residual variance (too small: the points are one cumulative curve).
struct PaperTrapLengthFit {
  bool ok = false;
  std::string reason;
  double lambda_d_L = 0, lambda_err_d_L = 0;  // NaN when !ok
  int points = 0;                             // trapped rods fitted
};
PaperTrapLengthFit fit_trap_length_paper(const std::vector<double>& trap_depths_d_L, long n_rods,
                                         int min_trapped = 5);

// Passing vs trapping (docs/index.md, "Regime"). The depths at which rods stop are exponential
// with rate 1/lambda, so with k rods arrested over a total exposure S (the sum over all rods of
// the depth at which each arrested or was last seen, as in lambda_ml) the exact two-sided
// interval of the rate gives lambda_lo = 2S / chi2_{(1+c)/2}(2k+2) and
// lambda_hi = 2S / chi2_{(1-c)/2}(2k) (infinite for k = 0). Against D_perc, the mean depth the
// rods that did not arrest percolated to (the deepest arrest when every rod arrested): trapping
// when lambda_hi < m D_perc (a bed m times deeper than the run explored would stop all but
// e^-m of the rods), passing when lambda_lo > m D_perc, undecided otherwise.
struct RegimeParams {
  double depth_multiple = 10;  // m
  double confidence = 0.95;    // c
};

enum class Regime { Trapping, Passing, Undecided };
const char* to_string(Regime r);

struct RegimeCall {
  Regime regime = Regime::Undecided;
  double lambda_lo_d_L = 0, lambda_hi_d_L = 0;  // interval of lambda (hi: +inf for k = 0)
  double depth_percolated_d_L = 0;              // D_perc
  double exposure_d_L = 0;                      // S
  int arrested = 0;                             // k
  std::string reason;                           // when nothing can be said (no rods)
};

RegimeCall classify_regime(const std::vector<double>& arrest_depths_d_L,
                           const std::vector<double>& free_depths_d_L, const RegimeParams& p = {});

// Quantile of the chi-squared distribution with an even number 2k of degrees of freedom
// (k >= 1): chi2_p(2k) / 2 is the p quantile of Gamma(k, 1), whose CDF is the Poisson tail
// 1 - sum_{i<k} e^-x x^i / i!. Bisection to 1e-12 relative.
double chi2_quantile_even(int k, double p);

struct CriticalLengthParams {
  int min_points = 3;  // (L*, lambda) points needed (2 parameters + 1 degree of freedom)
  // The paper's way: every point weighs the same (the errors are ignored) and the parameter
  // errors come from the residual variance (covariance scaled by chi2/dof whatever its size).
  bool unweighted = false;
};

struct CriticalLengthFit {
  bool ok = false;
  std::string reason;
  double Lstar_c = 0, Lstar_c_err = 0;
  double c = 0, c_err = 0;
  double correlation = 0;  // between c and L*_c
  double chi2 = 0;
  int dof = 0;
  int points = 0;
};

// Points with a non-finite or non-positive lambda or error are skipped.
CriticalLengthFit fit_critical_length(const std::vector<double>& Lstar,
                                      const std::vector<double>& lambda_d_L,
                                      const std::vector<double>& lambda_err_d_L,
                                      const CriticalLengthParams& p = {});

// The law with a free exponent, lambda/d_L = c / (L* - L*_c)^nu, fitted the same way (weighted,
// started from the exponent-1 fit); nu = 1 within its error says the paper's law holds.
struct CriticalPowerFit {
  bool ok = false;
  std::string reason;
  double Lstar_c = 0, Lstar_c_err = 0, c = 0, c_err = 0, nu = 0, nu_err = 0;
  double chi2 = 0;
  int dof = 0;
  int points = 0;
};
CriticalPowerFit fit_critical_power(const std::vector<double>& Lstar,
                                    const std::vector<double>& lambda_d_L,
                                    const std::vector<double>& lambda_err_d_L,
                                    const CriticalLengthParams& p = {});

// The L* of the paper's trapping fits at R = 7 (its Fig. 4: 0.54 to 1); a store's L* key within
// 0.006 of one of them is on the paper's grid.
inline constexpr double kPaperLstarGrid[] = {0.54, 0.57, 0.6, 0.65, 0.71, 0.86, 1.0};
bool on_paper_grid(double Lstar);

}  // namespace rodperc::index
