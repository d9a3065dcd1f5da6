#pragma once
// The static neighbour structure of a frozen bed: a coarse cell grid over the periodic box,
// built once per bed. It answers one question: which images of bed spheres come within a given
// distance of a segment (the rod axis)? Images are periodic in x and y, and in z only for the
// box and its images below the top face (docs/physics.md section 6: no bed above z = 0).
#include <cstdint>
#include <vector>

#include "bed/bed.hpp"

namespace rodperc {

// A per-rod list of bed-sphere images, structure of arrays. Exact as long as no constituent
// centre has moved more than `skin` since the build (the bed is static): then every sphere
// not listed is farther than contact.
struct CandidateList {
  std::vector<double> x, y, z;       // image centres [d_L], unwrapped coordinates
  std::vector<double> reach;         // (d_S + d_j) / 2: contact when the distance is below
  std::vector<double> reach2;        // reach^2
  std::vector<std::int32_t> sphere;  // index into the bed
  double r0[3] = {0, 0, 0};          // rod centre at build
  double u0[3] = {0, 0, 1};          // rod axis at build
  double skin = 0;
  std::int64_t builds = 0;

  std::size_t size() const { return x.size(); }
  void clear() {
    x.clear();
    y.clear();
    z.clear();
    reach.clear();
    reach2.clear();
    sphere.clear();
  }
};

class BedImageGrid {
 public:
  explicit BedImageGrid(const Bed& bed);

  // Fills `out` with every sphere image whose centre lies within (d_S + d_j)/2 + skin of the
  // segment r +- half_axis u. r is unwrapped (z may be far below -Lz).
  void gather(const double r[3], const double u[3], double half_axis, double d_S, double skin,
              CandidateList& out) const;

  const Bed& bed() const { return bed_; }

 private:
  const Bed& bed_;
  int nx_, ny_, nz_;
  double cx_, cy_, cz_;  // cell sizes
  double max_d_;
  std::vector<std::int32_t> cell_start_;  // CSR over cells
  std::vector<std::int32_t> cell_sphere_;
};

}  // namespace rodperc
