#include "dem/bed_image_grid.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace rodperc {

BedImageGrid::BedImageGrid(const Bed& bed) : bed_(bed) {
  if (bed.size() == 0) throw InputError("bed has no spheres");
  const auto& b = bed.box;
  if (!(b.Lx_d_L > 0 && b.Ly_d_L > 0 && b.Lz_d_L > 0)) throw InputError("bed box must be > 0");
  max_d_ = bed.max_diameter();
  // Cells of about one bed diameter: a rod's query touches ~3^3 cells.
  auto cells = [&](double L) {
    return std::max(1, static_cast<int>(std::floor(L / std::max(max_d_, 0.5))));
  };
  nx_ = cells(b.Lx_d_L);
  ny_ = cells(b.Ly_d_L);
  nz_ = cells(b.Lz_d_L);
  cx_ = b.Lx_d_L / nx_;
  cy_ = b.Ly_d_L / ny_;
  cz_ = b.Lz_d_L / nz_;
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_ * nz_;
  std::vector<std::int32_t> cell_of(bed.size());
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const int ix = std::min(nx_ - 1, static_cast<int>(b.wrap_x(bed.x[i]) / cx_));
    const int iy = std::min(ny_ - 1, static_cast<int>(b.wrap_y(bed.y[i]) / cy_));
    const int iz = std::min(nz_ - 1, static_cast<int>((b.wrap_z(bed.z[i]) + b.Lz_d_L) / cz_));
    cell_of[i] = static_cast<std::int32_t>((static_cast<std::size_t>(iz) * ny_ + iy) * nx_ + ix);
    ++cell_start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_sphere_.resize(bed.size());
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < bed.size(); ++i)
    cell_sphere_[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
}

namespace {
int floor_div(double x, double c) { return static_cast<int>(std::floor(x / c)); }
int wrap_index(int i, int n) { return ((i % n) + n) % n; }
}  // namespace

void BedImageGrid::gather(const double r[3], const double u[3], double half_axis, double d_S,
                          double skin, CandidateList& out) const {
  out.clear();
  const auto& b = bed_.box;
  const double reach_max = 0.5 * (d_S + max_d_) + skin;
  const double R = half_axis + reach_max;  // bounding sphere of the query capsule
  // Unwrapped cell ranges; cell index ix covers [ix*cx, (ix+1)*cx) in unwrapped x, with the
  // bed's z cells counted from -Lz: cell iz covers [-Lz + iz*cz, ...).
  const int ix0 = floor_div(r[0] - R, cx_), ix1 = floor_div(r[0] + R, cx_);
  const int iy0 = floor_div(r[1] - R, cy_), iy1 = floor_div(r[1] + R, cy_);
  const int iz0 = floor_div(r[2] + b.Lz_d_L - R, cz_);
  const int iz1 = std::min(floor_div(r[2] + b.Lz_d_L + R, cz_), nz_ - 1);  // nothing above z = 0
  for (int iz = iz0; iz <= iz1; ++iz) {
    const int wz = wrap_index(iz, nz_);
    const double sz = static_cast<double>((iz - wz) / nz_) * b.Lz_d_L;
    for (int iy = iy0; iy <= iy1; ++iy) {
      const int wy = wrap_index(iy, ny_);
      const double sy = static_cast<double>((iy - wy) / ny_) * b.Ly_d_L;
      for (int ix = ix0; ix <= ix1; ++ix) {
        const int wx = wrap_index(ix, nx_);
        const double sx = static_cast<double>((ix - wx) / nx_) * b.Lx_d_L;
        const std::size_t c = (static_cast<std::size_t>(wz) * ny_ + wy) * nx_ + wx;
        for (std::int32_t p = cell_start_[c]; p < cell_start_[c + 1]; ++p) {
          const std::int32_t j = cell_sphere_[p];
          // Wrapped coordinates of sphere j, then shifted to the image of this cell.
          const double X = b.wrap_x(bed_.x[j]) + sx;
          const double Y = b.wrap_y(bed_.y[j]) + sy;
          const double Z = b.wrap_z(bed_.z[j]) + sz;
          if (Z > 0.0) continue;
          const double dx = X - r[0], dy = Y - r[1], dz = Z - r[2];
          const double t = std::clamp(dx * u[0] + dy * u[1] + dz * u[2], -half_axis, half_axis);
          const double px = dx - t * u[0], py = dy - t * u[1], pz = dz - t * u[2];
          const double reach = 0.5 * (d_S + bed_.d[j]);
          const double lim = reach + skin;
          if (px * px + py * py + pz * pz >= lim * lim) continue;
          out.x.push_back(X);
          out.y.push_back(Y);
          out.z.push_back(Z);
          out.reach.push_back(reach);
          out.reach2.push_back(reach * reach);
          out.sphere.push_back(j);
        }
      }
    }
  }
  for (int k = 0; k < 3; ++k) {
    out.r0[k] = r[k];
    out.u0[k] = u[k];
  }
  out.skin = skin;
  ++out.builds;
}

}  // namespace rodperc
