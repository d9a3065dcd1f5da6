#pragma once
// The pore network of a bed: every cell of the periodic tetrahedralisation is a
// pore, every triangular facet a throat between the two pores it separates, with the sizes of
// pore_geometry.hpp. Periodic in x, y and z: the DEM's bed is the box and all its images below
// the top face, so the network of the box is the network of the bed at every depth; near the top
// face the pores that straddle z = 0 are open to the space above (the "top pores").
#include <array>
#include <vector>

#include "bed/bed.hpp"
#include "pores/periodic_tetrahedralisation.hpp"

namespace rodperc::pores {

struct Throat {
  int pore_a = 0, pore_b = 0;  // pore_b's stored position, shifted by shift * L, meets pore_a
  Image shift{};
  double diameter_d_L = 0;  // the largest sphere that passes (negative: closed by overlaps)
};

struct PoreNetwork {
  PeriodicBox box;
  bool polydisperse = false;  // weights differ: the power (regular) construction
  int hidden_spheres = 0;
  double margin_d_L = 0;
  // Pores whose tangent sphere overlaps the sphere across one of their faces (by more than
  // 1e-9 d_L). None in a Delaunay tetrahedralisation of equal spheres (the empty circumsphere
  // keeps the tangent sphere clear); for a polydisperse bed it counts where the power
  // construction differs locally from the additively weighted (Apollonius) one, whose pores
  // are exactly the empty tangent spheres: the measured size of the approximation.
  std::size_t pores_not_empty = 0;
  std::vector<double> pore_diameter_d_L;    // per pore (cell)
  std::vector<double> pore_centroid_z_d_L;  // centroid of the cell's four stored vertices
  std::vector<double> pore_top_z_d_L, pore_bottom_z_d_L;  // highest / lowest vertex
  std::vector<Throat> throats;
  // Per pore, the throat through the facet opposite vertex k, and whether the pore is that
  // throat's pore_a (else pore_b).
  std::vector<std::array<int, 4>> throat_of;
  std::vector<std::array<char, 4>> is_side_a;
  // Per pore, whether the facet opposite vertex k faces downward: its normal pointing out of
  // the pore has a negative z component. Every tetrahedron has at least one such facet, and in
  // a regular (or Delaunay) tetrahedralisation "above, across a downward facet" has no cycles
  // (Edelsbrunner's acyclicity theorem for regular complexes), so a walk that only takes
  // downward facets never returns to a pore.
  std::vector<std::array<char, 4>> facet_down;

  std::size_t pores() const { return pore_diameter_d_L.size(); }
};

// Throws InputError (naming the bed id) for what no tetrahedralisation of a bed can come from:
// fewer than 4 spheres, or centres that all lie on one line or one plane (within 1e-6 of the
// largest box side): a layer is not a bed, and its periodic network would have cells as large as
// the box. build_pore_network calls it first.
void check_tetrahedralisable(const Bed& bed);

// Throws what check_tetrahedralisable and tetrahedralise_periodic throw.
PoreNetwork build_pore_network(const Bed& bed, const Progress& progress = {});

// What `rodperc pores` will take for a bed of `spheres` spheres with `walks` walkers in all
// (walkers per R times the R values): wall seconds on one core of the machine it was measured on
// (docs/PORES.md, "Time and memory") and the peak resident memory in MB.
struct PoresCost {
  double seconds = 0;
  double megabytes = 0;
};
PoresCost estimate_pores_cost(std::size_t spheres, double walks);

}  // namespace rodperc::pores
