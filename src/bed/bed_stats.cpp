#include "bed/bed_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"

namespace rodperc {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

BedStats compute_bed_stats(const Bed& bed, double r_max_d_L, int bins) {
  const std::size_t n = bed.size();
  const PeriodicBox& box = bed.box;
  if (n == 0) throw InputError("bed stats: the bed has no spheres");
  if (bed.y.size() != n || bed.z.size() != n || bed.d.size() != n)
    throw InputError("bed stats: x, y, z and d have different lengths");
  for (double L : {box.Lx_d_L, box.Ly_d_L, box.Lz_d_L})
    if (!(std::isfinite(L) && L > 0))
      throw InputError("bed stats: box sides must be positive and finite");
  if (!(std::isfinite(r_max_d_L) && r_max_d_L > 0))
    throw InputError("bed stats: r_max_d_L = " + std::to_string(r_max_d_L) + " must be > 0");
  if (bins < 1) throw InputError("bed stats: bins = " + std::to_string(bins) + " must be >= 1");

  BedStats s;
  s.n = n;
  s.box = box;
  s.phi = bed.packing_fraction();
  const double L[3] = {box.Lx_d_L, box.Ly_d_L, box.Lz_d_L};
  const double Lmin = std::min({L[0], L[1], L[2]});
  s.r_max = std::min(r_max_d_L, 0.5 * Lmin);
  const double dmax = bed.max_diameter();
  const double width = s.r_max / bins;
  std::vector<double> count(static_cast<std::size_t>(bins), 0.0);

  // Nearest neighbour starts as the sphere's own periodic image.
  s.nn_distance.assign(n, Lmin);
  s.nn_gap.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.nn_gap[i] = Lmin - bed.d[i];

  auto visit = [&](std::size_t i, std::size_t j, bool histogram) {
    const double dx = PeriodicBox::min_image(bed.x[i] - bed.x[j], L[0]);
    const double dy = PeriodicBox::min_image(bed.y[i] - bed.y[j], L[1]);
    const double dz = PeriodicBox::min_image(bed.z[i] - bed.z[j], L[2]);
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double gap = r - 0.5 * (bed.d[i] + bed.d[j]);
    if (histogram) {
      if (r < s.r_max)
        count[std::min(static_cast<std::size_t>(r / width), count.size() - 1)] += 1.0;
      if (gap < 0) {
        ++s.overlapping_pairs;
        s.max_overlap = std::max(s.max_overlap, -gap);
      }
    }
    s.nn_distance[i] = std::min(s.nn_distance[i], r),
    s.nn_distance[j] = std::min(s.nn_distance[j], r);
    s.nn_gap[i] = std::min(s.nn_gap[i], gap), s.nn_gap[j] = std::min(s.nn_gap[j], gap);
  };

  // Every pair closer than rc is visited: the g(r) range and every possible overlap.
  const double rc = std::max(s.r_max, dmax);
  int nc[3];
  for (int a = 0; a < 3; ++a) nc[a] = static_cast<int>(L[a] / rc);
  if (nc[0] < 3 || nc[1] < 3 || nc[2] < 3) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) visit(i, j, true);
  } else {
    // Linked cells of side >= rc; a pair is visited from the sphere with the lower index.
    auto cidx = [&](double v, int a) {
      const double w = PeriodicBox::wrap(v, L[a]);
      return std::min(static_cast<int>(w / L[a] * nc[a]), nc[a] - 1);
    };
    std::vector<int> head(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2], -1), next(n), cell(n);
    for (std::size_t i = n; i-- > 0;) {
      cell[i] = (cidx(bed.x[i], 0) * nc[1] + cidx(bed.y[i], 1)) * nc[2] + cidx(bed.z[i], 2);
      next[i] = head[cell[i]];
      head[cell[i]] = static_cast<int>(i);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = cell[i] / (nc[1] * nc[2]), cy = cell[i] / nc[2] % nc[1], cz = cell[i] % nc[2];
      for (int ox = -1; ox <= 1; ++ox)
        for (int oy = -1; oy <= 1; ++oy)
          for (int oz = -1; oz <= 1; ++oz) {
            const int c =
                (((cx + ox + nc[0]) % nc[0]) * nc[1] + (cy + oy + nc[1]) % nc[1]) * nc[2] +
                (cz + oz + nc[2]) % nc[2];
            for (int j = head[c]; j >= 0; j = next[j])
              if (static_cast<std::size_t>(j) > i) visit(i, static_cast<std::size_t>(j), true);
          }
    }
    // A nearest neighbour beyond rc may have been missed (sparse beds): search all for those.
    // An unvisited pair has r >= rc, so gap >= rc - dmax.
    for (std::size_t i = 0; i < n; ++i)
      if (s.nn_distance[i] >= rc || s.nn_gap[i] >= rc - dmax)
        for (std::size_t j = 0; j < n; ++j)
          if (j != i) visit(i, j, false);
  }

  const double rho = static_cast<double>(n) / box.volume();
  s.g_r_centres.resize(count.size());
  s.g_r.resize(count.size());
  for (std::size_t b = 0; b < count.size(); ++b) {
    const double r0 = static_cast<double>(b) * width, r1 = r0 + width;
    const double shell = 4.0 / 3.0 * std::numbers::pi * (r1 * r1 * r1 - r0 * r0 * r0);
    s.g_r_centres[b] = r0 + 0.5 * width;
    s.g_r[b] = 2.0 * count[b] / (static_cast<double>(n) * rho * shell);  // pairs counted once
    if (s.g_r[b] > s.g_peak) s.g_peak = s.g_r[b], s.g_peak_r = s.g_r_centres[b];
  }

  s.median_nn_gap = median(s.nn_gap);
  s.median_nn_distance = median(s.nn_distance);
  const auto [lo, hi] = std::minmax_element(s.nn_gap.begin(), s.nn_gap.end());
  s.gap_hist_lo = *lo;
  s.gap_hist_width = (*hi > *lo) ? (*hi - *lo) / bins : 1.0;
  s.gap_hist.assign(static_cast<std::size_t>(bins), 0);
  for (double g : s.nn_gap) {
    const auto b = static_cast<std::size_t>((g - s.gap_hist_lo) / s.gap_hist_width);
    ++s.gap_hist[std::min(b, s.gap_hist.size() - 1)];
  }
  return s;
}

}  // namespace rodperc
