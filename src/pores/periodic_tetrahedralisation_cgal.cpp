// The only translation unit that includes CGAL (header-only, slow to compile).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "pores/periodic_tetrahedralisation.hpp"
#include "pores/pore_geometry.hpp"

namespace rodperc::pores {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VInfo {
  int sphere = -1;
  Image image{};
};
using Vbase = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<VInfo, K, Vbase>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using RT = CGAL::Regular_triangulation_3<K, Tds>;
using WPoint = K::Weighted_point_3;

// (sphere, image) of a vertex, ordered lexicographically (a translation-invariant order).
using Label = std::pair<int, Image>;
using Key = std::array<int, 16>;  // the four labels relative to the anchor, sorted

struct Normalised {
  int anchor = 0;  // vertex index of the anchor
  Image shift{};   // the anchor's image: the cell is the canonical copy shifted by this
  Key key{};
};

Normalised normalise(const std::array<Label, 4>& v) {
  Normalised n;
  for (int k = 1; k < 4; ++k)
    if (v[k] < v[n.anchor]) n.anchor = k;
  n.shift = v[n.anchor].second;
  std::array<Label, 4> rel = v;
  for (Label& l : rel)
    for (int a = 0; a < 3; ++a) l.second[a] -= n.shift[a];
  std::sort(rel.begin(), rel.end());
  for (int k = 0; k < 4; ++k) {
    n.key[4 * k] = rel[k].first;
    for (int a = 0; a < 3; ++a) n.key[4 * k + 1 + a] = rel[k].second[a];
  }
  return n;
}

std::array<Label, 4> labels(RT::Cell_handle c) {
  std::array<Label, 4> v;
  for (int k = 0; k < 4; ++k) v[k] = {c->vertex(k)->info().sphere, c->vertex(k)->info().image};
  return v;
}

// Coordinates and box sides are snapped to multiples of 2^-40 d_L (1e-12 d_L, far below any
// length that matters) so that an image, centre + k L, is an exact translate in double
// arithmetic: CGAL's exact predicates then see every image of a (nearly) degenerate group of
// cospherical centres, such as a lattice's octahedra, the same way and split them alike; with
// rounded translates the copies of one periodic cell could be cut differently and not match.
double snap(double v) { return std::ldexp(std::nearbyint(std::ldexp(v, 40)), -40); }

// One attempt with a given margin; false when the margin was too small.
bool build(const Bed& bed, double margin, PeriodicTetrahedralisation& out, std::string& why,
           const Progress& progress) {
  auto tell = [&](const char* stage, double f) {
    if (progress) progress(stage, f);
  };
  const double L[3] = {snap(bed.box.Lx_d_L), snap(bed.box.Ly_d_L), snap(bed.box.Lz_d_L)};
  const double lo[3] = {-margin, -margin, -L[2] - margin};
  const double hi[3] = {L[0] + margin, L[1] + margin, margin};
  int reach[3];
  for (int a = 0; a < 3; ++a) reach[a] = static_cast<int>(std::ceil(margin / L[a]));

  std::vector<std::pair<WPoint, VInfo>> pts;
  pts.reserve(bed.size() * 2);
  double w_max = 0;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const double r = 0.5 * bed.d[i];
    w_max = std::max(w_max, r * r);
    const double c[3] = {snap(bed.x[i]), snap(bed.y[i]), snap(bed.z[i])};
    for (int ix = -reach[0]; ix <= reach[0]; ++ix)
      for (int iy = -reach[1]; iy <= reach[1]; ++iy)
        for (int iz = -reach[2]; iz <= reach[2]; ++iz) {
          const Image im{ix, iy, iz};
          double p[3];
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            p[a] = c[a] + im[a] * L[a];
            inside = inside && p[a] >= lo[a] && p[a] <= hi[a];
          }
          if (!inside) continue;
          VInfo info;
          info.sphere = static_cast<int>(i);
          info.image = im;
          pts.emplace_back(WPoint(K::Point_3(p[0], p[1], p[2]), r * r), info);
        }
  }
  RT rt;
  // In chunks, so that a large bed can report progress: each chunk is spatially sorted and
  // inserted as one range, as a single insert of all points would be.
  constexpr std::size_t kChunk = std::size_t(1) << 16;
  for (std::size_t b = 0; b < pts.size(); b += kChunk) {
    const std::size_t e = std::min(pts.size(), b + kChunk);
    rt.insert(pts.begin() + static_cast<std::ptrdiff_t>(b),
              pts.begin() + static_cast<std::ptrdiff_t>(e));
    tell("tetrahedralising", double(e) / double(pts.size()));
  }
  if (rt.dimension() != 3) throw InputError("pores: the bed's centres do not span 3 dimensions");

  // Spheres that are no vertex of the original copy (hidden by overlapping neighbours).
  std::vector<char> seen(bed.size(), 0);
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
    seen[static_cast<std::size_t>(v->info().sphere)] = 1;
  out.hidden_spheres = static_cast<int>(std::count(seen.begin(), seen.end(), 0));

  auto ball = [&](const Label& l) {
    const std::size_t i = static_cast<std::size_t>(l.first);
    return Ball{bed.x[i] + l.second[0] * L[0], bed.y[i] + l.second[1] * L[1],
                bed.z[i] + l.second[2] * L[2], 0.5 * bed.d[i]};
  };

  std::map<Key, int> index_of;
  std::vector<RT::Cell_handle> handle;
  out.cells.clear();
  const double cells_total = static_cast<double>(rt.number_of_finite_cells());
  std::size_t cells_seen = 0;
  for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
    if ((++cells_seen & 0xffff) == 0)
      tell("collecting the periodic cells", double(cells_seen) / cells_total);
    const auto v = labels(c);
    const Normalised n = normalise(v);
    if (n.shift != Image{0, 0, 0}) continue;
    const OrthoSphere o = ortho_sphere(ball(v[0]), ball(v[1]), ball(v[2]), ball(v[3]));
    if (!o.ok) {
      why = "a flat cell";
      return false;
    }
    const double reach_ball = std::sqrt(std::max(o.rho, 0.0) + w_max);
    const double oc[3] = {o.x, o.y, o.z};
    for (int a = 0; a < 3; ++a)
      if (oc[a] - reach_ball < lo[a] || oc[a] + reach_ball > hi[a]) {
        why = "a cell reaching beyond the image shell";
        return false;
      }
    if (!index_of.emplace(n.key, static_cast<int>(out.cells.size())).second) {
      why = "a cell found twice";
      return false;
    }
    PeriodicCell cell;
    for (int k = 0; k < 4; ++k) {
      cell.sphere[k] = v[k].first;
      cell.image[k] = v[k].second;
    }
    out.cells.push_back(cell);
    handle.push_back(c);
  }
  for (std::size_t ci = 0; ci < out.cells.size(); ++ci) {
    if (((ci + 1) & 0xffff) == 0)
      tell("joining the periodic cells", double(ci + 1) / double(out.cells.size()));
    PeriodicCell& cell = out.cells[ci];
    for (int k = 0; k < 4; ++k) {
      const RT::Cell_handle nb = handle[ci]->neighbor(k);
      if (rt.is_infinite(nb)) {
        why = "a cell on the hull of the image shell";
        return false;
      }
      const auto v = labels(nb);
      const Normalised n = normalise(v);
      const auto it = index_of.find(n.key);
      if (it == index_of.end()) {
        why = "a neighbour with no canonical copy";
        return false;
      }
      const PeriodicCell& other = out.cells[static_cast<std::size_t>(it->second)];
      // The vertex of nb opposite the shared facet, in the canonical copy's images.
      const int opp = nb->index(handle[ci]);
      Label want = v[opp];
      for (int a = 0; a < 3; ++a) want.second[a] -= n.shift[a];
      int facet = -1;
      for (int j = 0; j < 4; ++j)
        if (other.sphere[j] == want.first && other.image[j] == want.second) facet = j;
      if (facet < 0) {
        why = "a neighbour that does not share the facet";
        return false;
      }
      cell.neighbour[k] = it->second;
      cell.neighbour_shift[k] = n.shift;
      cell.neighbour_facet[k] = facet;
    }
  }
  out.margin_d_L = margin;
  return true;
}

}  // namespace

PeriodicTetrahedralisation tetrahedralise_periodic(const Bed& bed, const Progress& progress) {
  const double L[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
  for (double l : L)
    if (!(l > 0) || !std::isfinite(l))
      throw InputError("pores: bed box sides must be positive and finite");
  if (bed.size() < 4)
    throw InputError("pores: a bed needs at least 4 spheres, got " + std::to_string(bed.size()));
  double d_max = 0;
  for (double d : bed.d) d_max = std::max(d_max, d);
  const double l_max = std::max({L[0], L[1], L[2]});
  // A dense packing's empty spheres are smaller than a sphere diameter: 2 d_max is plenty; a
  // loose or tiny bed may need more.
  PeriodicTetrahedralisation out;
  std::string why;
  for (double margin = 2.0 * d_max; margin <= 2.0 * l_max + 4.0 * d_max; margin *= 1.6)
    if (build(bed, margin, out, why, progress)) return out;
  // Every bed whose centres fill the box closes within a few diameters; one that does not
  // close within twice the box leaves empty regions as large as the box.
  throw InputError("pores: bed " + bed.id +
                   " has no closed periodic tetrahedralisation with image margins up to twice "
                   "the box (last try: " +
                   why +
                   "): its centres leave empty regions about as large as the box (a layer, a "
                   "line, a cluster), which is not a bed");
}

}  // namespace rodperc::pores
