#include "pores/pore_stats.hpp"

#include <algorithm>
#include <cmath>

#include "pores/pore_geometry.hpp"

namespace rodperc::pores {

namespace {

// Linear interpolation between order statistics (type 7, numpy's default).
double quantile_sorted(const std::vector<double>& s, double q) {
  if (s.empty()) return std::nan("");
  const double h = q * static_cast<double>(s.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= s.size()) return s.back();
  return s[i] + (h - static_cast<double>(i)) * (s[i + 1] - s[i]);
}

}  // namespace

SizeDistribution size_distribution(const std::vector<double>& sizes, double lo, double hi,
                                   int bins) {
  SizeDistribution d;
  d.count = sizes.size();
  d.quantile_levels = {0.05, 0.25, 0.5, 0.75, 0.95};
  d.hist_lo_d_L = lo;
  d.hist_width_d_L = (hi - lo) / bins;
  d.hist.assign(static_cast<std::size_t>(bins), 0);
  d.ratio_hist.assign(100, 0);
  if (sizes.empty()) {
    d.quantiles_d_L.assign(d.quantile_levels.size(), std::nan(""));
    d.mean_d_L = d.min_d_L = d.max_d_L = std::nan("");
    return d;
  }
  std::vector<double> s = sizes;
  // NaN sizes (a throat between spheres that interpenetrate so far that no circle touches all
  // three) go last: plain < on NaN is no ordering for std::sort. Quantiles that reach them, the
  // mean and the max are NaN, printed as such.
  std::sort(s.begin(), s.end(),
            [](double a, double b) { return a < b || (!std::isnan(a) && std::isnan(b)); });
  double sum = 0;
  for (double x : s) {
    sum += x;
    long k = static_cast<long>(std::floor((x - lo) / d.hist_width_d_L));
    k = std::clamp(k, 0L, static_cast<long>(bins) - 1);
    ++d.hist[static_cast<std::size_t>(k)];
  }
  d.mean_d_L = sum / static_cast<double>(s.size());
  double ratio_sum = 0;
  const long last = static_cast<long>(d.ratio_hist.size()) - 1;
  for (double x : s) {
    const double ratio = 1.0 / x;
    ratio_sum += ratio;
    long k = (x > 0) ? static_cast<long>(std::floor((ratio - d.ratio_hist_lo) / d.ratio_hist_width))
                     : last;
    k = std::clamp(k, 0L, last);
    ++d.ratio_hist[static_cast<std::size_t>(k)];
  }
  d.mean_size_ratio = ratio_sum / static_cast<double>(s.size());
  d.min_d_L = s.front();
  d.max_d_L = s.back();
  for (double q : d.quantile_levels) d.quantiles_d_L.push_back(quantile_sorted(s, q));
  return d;
}

PoreSummary summarise(const PoreNetwork& net) {
  PoreSummary s;
  s.n_pores = net.pores();
  s.n_throats = net.throats.size();
  std::vector<double> t;
  t.reserve(net.throats.size());
  for (const Throat& th : net.throats) t.push_back(th.diameter_d_L);
  s.throats = size_distribution(t, 0.0, 1.0, 100);
  s.pores = size_distribution(net.pore_diameter_d_L, 0.0, 1.0, 100);
  for (double x : t)
    if (x < kThreeSphereThroat_d_L - s.narrow_throat_tolerance_d_L) ++s.narrow_throats;
  s.narrow_throat_fraction = t.empty() ? 0 : double(s.narrow_throats) / double(t.size());
  s.narrowest_throat_d_L = s.throats.min_d_L;
  s.throat_size_ratio_median = 1.0 / s.throats.quantiles_d_L[2];
  s.mean_pore_size_ratio = 1.0 / s.pores.mean_d_L;
  s.median_pore_size_ratio = 1.0 / s.pores.quantiles_d_L[2];
  return s;
}

}  // namespace rodperc::pores
