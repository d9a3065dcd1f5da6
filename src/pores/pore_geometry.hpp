#pragma once
// Exact geometry of one pore and one throat of a sphere packing, lengths in d_L.
//
// A throat is a triangular face of the tetrahedralisation: its size is the diameter of the
// largest sphere that passes between its three spheres, taken (as in Delaunay pore-network
// models of packings) in the plane of the three centres: the circle in that plane that is
// externally tangent to the three great circles (the inner Soddy circle; Descartes' theorem
// gives it for touching spheres). A pore is a tetrahedron: its size is the diameter of the
// sphere externally tangent to its four spheres (for equal spheres: circumradius minus the
// sphere radius). Both are exact for any radii; negative sizes mean the spheres overlap so much
// that no gap is left.
#include <array>
#include <cmath>

namespace rodperc::pores {

struct Ball {
  double x = 0, y = 0, z = 0, r = 0;  // centre and radius [d_L]
};

// The paper's numbers: the throat of three touching unit spheres, 2/sqrt(3) - 1, its size
// ratio R_t = 1 / throat = 6.464, and the paper's R_p = 4.5 ("indicative of the mean pore").
inline const double kThreeSphereThroat_d_L = 2.0 / std::sqrt(3.0) - 1.0;
inline const double kR_t = 1.0 / kThreeSphereThroat_d_L;
inline constexpr double kR_p = 4.5;

// Diameter of the largest sphere centred in the plane of a, b, c that touches none of them
// (NaN when the three centres are collinear).
double throat_diameter_d_L(const Ball& a, const Ball& b, const Ball& c);

// The sphere externally tangent to the four (r is NaN for a flat tetrahedron), and its
// diameter.
Ball tangent_sphere(const Ball& a, const Ball& b, const Ball& c, const Ball& d);
double pore_diameter_d_L(const Ball& a, const Ball& b, const Ball& c, const Ball& d);

// The orthogonal sphere of four weighted points (weights r^2): centre o and
// rho = |o - c_i|^2 - r_i^2, the same for the four. Power-diagram (regular) tetrahedra are
// those whose orthogonal sphere has no other sphere with |o - c_j|^2 - r_j^2 < rho.
struct OrthoSphere {
  double x = 0, y = 0, z = 0, rho = 0;
  bool ok = false;  // false for a flat tetrahedron
};
OrthoSphere ortho_sphere(const Ball& a, const Ball& b, const Ball& c, const Ball& d);

}  // namespace rodperc::pores
