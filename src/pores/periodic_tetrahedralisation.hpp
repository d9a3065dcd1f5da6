#pragma once
// The periodic regular (power) tetrahedralisation of a bed's sphere centres with weights r^2,
// periodic in x, y and z. For a monodisperse bed all weights are equal and it is the Delaunay
// tetrahedralisation. Plain data: the CGAL code behind it lives in one translation unit
// (periodic_tetrahedralisation_cgal.cpp), so nothing else compiles CGAL headers.
//
// Why not CGAL's Periodic_3_Delaunay_triangulation_3 / Periodic_3_regular_triangulation_3:
// in CGAL 5.5 (Debian bookworm) their fundamental domain must be a cube (a precondition of
// Periodic_3_triangulation_3), and a bed box is not (the paper's is about 20 x 20 x 36 before
// compression), while rescaling an axis does not preserve the Delaunay property. So the
// periodic tetrahedralisation is read off a plain Regular_triangulation_3 of the centres and
// their images within a margin around the box: a cell whose anchor (its vertex of smallest
// (sphere, image)) is the original sphere is kept when its orthogonal sphere, grown by the
// largest weight, lies inside the region where every image is present. Such a cell is exactly
// a cell of the periodic tetrahedralisation (no image outside the region can be in conflict with
// it), and the network is accepted only when every facet of every kept cell finds its
// neighbour among the kept cells; otherwise the margin grows and the build is redone.
#include <array>
#include <functional>
#include <vector>

#include "bed/bed.hpp"

namespace rodperc::pores {

using Image = std::array<int, 3>;  // periodic image (ix, iy, iz): position + image * (Lx, Ly, Lz)

struct PeriodicCell {
  std::array<int, 4> sphere{};             // bed indices of the four vertices
  std::array<Image, 4> image{};            // vertex k sits at centre(sphere[k]) + image[k] * L
  std::array<int, 4> neighbour{};          // cell across the facet opposite vertex k
  std::array<Image, 4> neighbour_shift{};  // that cell's stored vertices, shifted by this image
  std::array<int, 4> neighbour_facet{};    // the same facet's index in the neighbour
};

struct PeriodicTetrahedralisation {
  std::vector<PeriodicCell> cells;
  double margin_d_L = 0;   // width of the image shell that was needed
  int hidden_spheres = 0;  // spheres that are no vertex (possible only with overlaps)
};

// Told now and then what is being done and which fraction of it is done (0 to 1), for a
// progress line on large beds; called from the computing thread, often (every 2^16 points or
// cells): the callee decides how often to print.
using Progress = std::function<void(const char* stage, double fraction)>;

// Throws InputError for a bed with fewer than 4 spheres or non-positive box sides, and when no
// margin up to twice the box gives a closed network: centres that leave empty regions about as
// large as the box (a layer, a line, a cluster) are not a bed.
PeriodicTetrahedralisation tetrahedralise_periodic(const Bed& bed, const Progress& progress = {});

}  // namespace rodperc::pores
