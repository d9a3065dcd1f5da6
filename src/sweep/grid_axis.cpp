#include "sweep/grid_axis.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/rod_geometry.hpp"

namespace rodperc {

std::vector<double> expand_range(double from, double to, double step) {
  const auto k = static_cast<long long>(std::floor((to - from) / step + 1e-9));
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(std::max(k + 1, 0LL)));
  for (long long i = 0; i <= k; ++i) out.push_back(round12(from + static_cast<double>(i) * step));
  return out;
}

std::vector<double> expand_range_count(double from, double to, std::size_t count) {
  std::vector<double> out;
  out.reserve(count);
  const double last = static_cast<double>(std::max<std::size_t>(count, 2) - 1);
  for (std::size_t i = 0; i < count; ++i)
    out.push_back(i == count - 1 && count > 1
                      ? to
                      : round12(from + (to - from) * static_cast<double>(i) / last));
  return out;
}

}  // namespace rodperc
