#pragma once
// The points of a range of values, the one expansion of every range rodperc reads: the grid
// axes of a sweep ({"from", "to", "step" | "count"}, docs/sweep_format.md) and `rodperc pores
// --trap-R FROM:TO:STEP`, so that a pore prediction at an R of a sweep's range is at the R its
// tasks ran with, bit for bit.
//
//   expand_range(5.5, 7.0, 0.1)        // 5.5, 5.6, ..., 7.0 (16 points)
//   expand_range_count(0.1, 1.0, 4)    // 0.1, 0.4, 0.7, 1.0
#include <cstddef>
#include <vector>

namespace rodperc {

// from + i step for i = 0..k, k = floor((to - from) / step + 1e-9) (to itself despite
// round-off), each rounded to 12 significant digits (round12): 5.5 + 6 * 0.1 is 6.1, not
// 6.1000000000000005. The caller checks to >= from, step > 0 and the number of points.
std::vector<double> expand_range(double from, double to, double step);

// count points from `from` to `to` evenly, rounded as above; the last is `to` exactly.
std::vector<double> expand_range_count(double from, double to, std::size_t count);

}  // namespace rodperc
