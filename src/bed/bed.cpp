#include "bed/bed.hpp"

#include <algorithm>
#include <numbers>

namespace rodperc {

double Bed::max_diameter() const {
  double m = 0.0;
  for (double di : d) m = std::max(m, di);
  return m;
}

double Bed::packing_fraction() const {
  double v = 0.0;
  for (double di : d) v += std::numbers::pi * di * di * di / 6.0;
  return v / box.volume();
}

}  // namespace rodperc
