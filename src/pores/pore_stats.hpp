#pragma once
// Distributions of a pore network's throat and pore sizes, in d_L and as size ratios
// d_L / size (the paper's R of the sphere that just fits), against the paper's two numbers:
// R_t = 6.464 (the throat of three touching spheres, the narrowest throat of a packing without
// overlaps) and R_p = 4.5 (the paper's guess at the mean pore).
#include <vector>

#include "pores/pore_network.hpp"

namespace rodperc::pores {

struct SizeDistribution {
  std::size_t count = 0;
  double mean_d_L = 0, min_d_L = 0, max_d_L = 0;
  std::vector<double> quantile_levels;  // 0.05, 0.25, 0.5, 0.75, 0.95
  std::vector<double> quantiles_d_L;
  // Histogram: bin k covers hist_lo + [k, k+1) hist_width; sizes outside fall in the end bins.
  double hist_lo_d_L = 0, hist_width_d_L = 0;
  std::vector<long> hist;
  // The same sizes as size ratios d_L / size (the R of the sphere that just fits): their mean,
  // and a histogram whose bin k covers ratio_hist_lo + [k, k+1) ratio_hist_width (1 to 11 by
  // 0.1; closed gaps, size <= 0, and ratios beyond fall in the last bin).
  double mean_size_ratio = 0;
  double ratio_hist_lo = 1, ratio_hist_width = 0.1;
  std::vector<long> ratio_hist;
};

SizeDistribution size_distribution(const std::vector<double>& sizes_d_L, double lo_d_L,
                                   double hi_d_L, int bins);

struct PoreSummary {
  std::size_t n_pores = 0, n_throats = 0;
  SizeDistribution throats, pores;
  // Throats narrower than the three-touching-sphere throat by more than `tolerance`: none in
  // a packing without overlaps (the three-sphere throat is the smallest possible one).
  double narrow_throat_tolerance_d_L = 1e-9;
  std::size_t narrow_throats = 0;
  double narrow_throat_fraction = 0;
  double narrowest_throat_d_L = 0;
  double throat_size_ratio_median = 0;  // d_L / median throat
  double mean_pore_size_ratio = 0;      // d_L / mean pore diameter, to compare with R_p
  double median_pore_size_ratio = 0;    // d_L / median pore diameter
};

PoreSummary summarise(const PoreNetwork& net);

}  // namespace rodperc::pores
