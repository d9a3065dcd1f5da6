#include "bed/bed_check.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "core/error.hpp"

namespace rodperc {

namespace {

std::string shortest(double v) {
  char buf[64];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, p);
}

std::string g4(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

std::string BedSource::where(std::size_t i) const {
  if (i < lines.size()) return name + ":" + std::to_string(lines[i]);
  return name + ": sphere " + std::to_string(i) + " (indices from 0)";
}

std::string coordinate_problem(const std::string& what, double v, double lo, double hi) {
  if (v >= lo && v < hi) return "";
  return what + " = " + shortest(v) + " is outside [" + shortest(lo) + ", " + shortest(hi) + ")";
}

OverlapFinding find_overlaps(const Bed& bed, const BedCheck& check) {
  OverlapFinding f;
  const std::size_t n = bed.size();
  if (n < 2) return f;
  const double frac = bed.origin == "protocol" ? kProtocolOverlapFraction : kDefaultOverlapFraction;
  const double L[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  const double lo[3] = {0.0, 0.0, -L[2]};
  // Each pair is examined once, from its larger sphere (order by diameter, then index), within
  // that sphere's diameter (the contact distance (d_i + d_j) / 2 of a smaller partner is at most
  // d_i). Cells of the median diameter keep that O(N) for a polydisperse bed too (only the few
  // large spheres search many cells), and at most about 2 cells per sphere keep a sparse bed's
  // grid small.
  std::vector<double> ds(bed.d);
  std::nth_element(ds.begin(), ds.begin() + static_cast<std::ptrdiff_t>(n / 2), ds.end());
  const double h = std::max(ds[n / 2], std::cbrt(L[0] * L[1] * L[2] / (2.0 * double(n))));
  long nc[3];
  double cw[3];
  for (int a = 0; a < 3; ++a) {
    nc[a] = std::clamp(static_cast<long>(std::floor(L[a] / h)), 1L, 1L << 20);
    cw[a] = L[a] / double(nc[a]);
  }
  auto cell_index = [&](double v, int a) {
    long k = static_cast<long>(std::floor((v - lo[a]) / cw[a])) % nc[a];
    return k < 0 ? k + nc[a] : k;
  };
  const std::size_t ncell = static_cast<std::size_t>(nc[0] * nc[1] * nc[2]);
  std::vector<std::uint32_t> start(ncell + 1, 0), member(n);
  std::vector<std::size_t> cell_of(n);
  const double* P[3] = {bed.x.data(), bed.y.data(), bed.z.data()};
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = static_cast<std::size_t>(
        (cell_index(P[0][i], 0) * nc[1] + cell_index(P[1][i], 1)) * nc[2] + cell_index(P[2][i], 2));
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) member[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double di = bed.d[i];
    long k0[3], k1[3];
    for (int a = 0; a < 3; ++a) {
      k0[a] = static_cast<long>(std::floor((P[a][i] - lo[a] - di) / cw[a]));
      k1[a] = static_cast<long>(std::floor((P[a][i] - lo[a] + di) / cw[a]));
      if (k1[a] - k0[a] + 1 >= nc[a]) k0[a] = 0, k1[a] = nc[a] - 1;
    }
    for (long kx = k0[0]; kx <= k1[0]; ++kx)
      for (long ky = k0[1]; ky <= k1[1]; ++ky)
        for (long kz = k0[2]; kz <= k1[2]; ++kz) {
          const long cx = ((kx % nc[0]) + nc[0]) % nc[0], cy = ((ky % nc[1]) + nc[1]) % nc[1],
                     cz = ((kz % nc[2]) + nc[2]) % nc[2];
          const std::size_t c = static_cast<std::size_t>((cx * nc[1] + cy) * nc[2] + cz);
          for (std::uint32_t m = start[c]; m < start[c + 1]; ++m) {
            const std::size_t j = member[m];
            const double dj = bed.d[j];
            if (!(dj < di || (dj == di && j < i))) continue;
            double r2 = 0;
            for (int a = 0; a < 3; ++a) {
              const double dx = PeriodicBox::min_image(P[a][j] - P[a][i], L[a]);
              r2 += dx * dx;
            }
            const double contact = 0.5 * (di + dj);
            if (!(r2 < contact * contact)) continue;
            const double ov = contact - std::sqrt(r2);
            const double allowed =
                check.allow_overlap_d_L >= 0 ? check.allow_overlap_d_L : frac * std::min(di, dj);
            const bool same = r2 == 0;
            if (!(ov > allowed) && !same) continue;
            ++f.pairs_beyond;
            const bool worse = same ? !f.coincident : (!f.coincident && ov > f.overlap_d_L);
            if (worse || f.pairs_beyond == 1) {
              f.i = std::min(i, j), f.j = std::max(i, j);
              f.overlap_d_L = ov, f.allowed_d_L = allowed, f.coincident = same;
            }
          }
        }
  }
  return f;
}

void check_bed(const Bed& bed, const BedSource& src, const BedCheck& check) {
  auto fail = [](const std::string& where, const std::string& what) {
    throw InputError(where + ": " + what);
  };
  static const char* axis[3] = {"Lx", "Ly", "Lz"};
  const double L[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  for (int a = 0; a < 3; ++a)
    if (!(L[a] > 0 && L[a] <= kMaxBoxSide_d_L))
      fail(src.name, std::string("box side ") + axis[a] + " = " + shortest(L[a]) +
                         " is invalid: need 0 < " + axis[a] + " <= " + shortest(kMaxBoxSide_d_L) +
                         " d_L");
  if (L[0] * L[1] * L[2] > kMaxBoxVolume_d_L3)
    fail(src.name, "box volume Lx*Ly*Lz = " + shortest(L[0] * L[1] * L[2]) +
                       " is too large: at most " + shortest(kMaxBoxVolume_d_L3) + " d_L^3");
  const std::size_t n = bed.size();
  if (n == 0) fail(src.name, "no spheres");
  if (bed.y.size() != n || bed.z.size() != n || bed.d.size() != n)
    fail(src.name, "x, y, z and d have different lengths");
  const double min_side = std::min({L[0], L[1], L[2]});
  const double lo[3] = {0.0, 0.0, -L[2]};
  static const char* col[3] = {"x", "y", "z"};
  for (std::size_t i = 0; i < n; ++i) {
    const double d = bed.d[i];
    if (!(d >= kMinDiameter_d_L && d <= kMaxDiameter_d_L))
      fail(src.where(i), "diameter d = " + shortest(d) + " is invalid: need " +
                             shortest(kMinDiameter_d_L) + " <= d <= " + shortest(kMaxDiameter_d_L) +
                             " d_L");
    if (!(d < min_side))
      fail(src.where(i), "diameter d = " + shortest(d) +
                             " does not fit the box: need d < the smallest box side " +
                             shortest(min_side));
    const double p[3] = {bed.x[i], bed.y[i], bed.z[i]};
    for (int a = 0; a < 3; ++a)
      if (const std::string w = coordinate_problem(col[a], p[a], lo[a], lo[a] + L[a]); !w.empty())
        fail(src.where(i), w + " (the box of the bed)");
  }
  const OverlapFinding f = find_overlaps(bed, check);
  if (f.pairs_beyond == 0) return;
  const std::string other = f.j < src.lines.size()
                                ? "the sphere of line " + std::to_string(src.lines[f.j])
                                : "sphere " + std::to_string(f.j);
  if (f.coincident)
    fail(src.where(f.i),
         "this sphere and " + other + " have the same centre: coincident spheres are not a bed");
  const bool by_default = check.allow_overlap_d_L < 0;
  const double frac = bed.origin == "protocol" ? kProtocolOverlapFraction : kDefaultOverlapFraction;
  fail(src.where(f.i),
       "this sphere and " + other + " overlap by " + g4(f.overlap_d_L) + " d_L (" +
           std::to_string(f.pairs_beyond) + (f.pairs_beyond == 1 ? " pair" : " pairs") +
           " beyond the tolerance, the largest shown); the tolerance is " +
           (by_default ? g4(frac) + " of the smaller diameter (" + g4(f.allowed_d_L) + " d_L)"
                       : check.option + " " + g4(check.allow_overlap_d_L) + " d_L") +
           ": pass " + check.option + " D to accept overlaps up to D d_L");
}

}  // namespace rodperc
