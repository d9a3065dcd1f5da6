#pragma once
// Percolation and trapping of spheres predicted from the pore network alone.
//
// A sphere of diameter d_S = d_L / R goes from a pore to a neighbour when the throat between
// them is wider: diameter_d_L > d_S.
//
// Threshold: the largest sphere that can travel downward without limit is set by the bottleneck
// (maximin) path of the periodic network. Throats are added widest first to a union-find that
// keeps, per pore, its z image relative to the root of its cluster; the first throat that joins
// two pores already in one cluster at different z images closes a loop that winds through the
// box in z, i.e. a path from a pore to its own image a box below (and so, repeated, without
// limit; such a cluster crosses every depth, the top face included). Its width is d_max and
// R_perc = d_L / d_max: spheres with R > R_perc can percolate for ever, those with R < R_perc
// cannot.
//
// Trapping depth: a sphere is released in a random top pore (a pore straddling z = 0, the top
// face) and moves only downward: from its pore through a downward-facing facet (outward normal
// with a negative z component: the sphere resting in a pore under gravity leans on those) whose
// throat is wider than d_S, chosen uniformly among the admissible ones. It stops in the first
// pore with no admissible downward throat; its trap depth is the depth of that pore's centroid
// below the top face (0 if above it). The walk never revisits a pore (pore_network.hpp), so it
// ends; spheres still moving at depth_cap_d_L are counted as passing (censored there). This
// is a quasi-static picture: no bouncing, no climbing, no sideways rolling through vertical
// facets.
#include <cstdint>
#include <vector>

#include "pores/pore_network.hpp"

namespace rodperc::pores {

struct Bottleneck {
  bool percolates = false;  // false only for a network that never winds in z
  double d_max_d_L = 0;     // width of the throat that closes the first z-winding loop
  double R_perc = 0;        // d_L / d_max
  int throat = -1;
};

Bottleneck bottleneck_threshold(const PoreNetwork& net);

struct TrapDepthPrediction {
  double R = 0;
  int walkers = 0, stopped = 0;
  double depth_cap_d_L = 0;
  std::vector<double> stop_depths_d_L;  // of the stopped walkers
  double stopped_fraction = 0;
  double mean_stop_depth_d_L = 0;  // NaN when none stopped
  // Exponential F(D) = 1 - exp(-D / lambda) with the passing walkers censored at the cap:
  // maximum likelihood lambda = (sum of stop depths + passing * cap) / stopped (infinite when
  // none stopped), the same estimator as rodperc index's lambda_ml.
  double lambda_ml_d_L = 0;
};

// Throws InputError for R <= 1, walkers < 1 or depth_cap_d_L <= 0.
TrapDepthPrediction predict_trap_depths(const PoreNetwork& net, double R, int walkers,
                                        std::uint64_t seed, double depth_cap_d_L);

// The top pores and the z image (in boxes) in which each straddles z = 0.
struct TopPore {
  int pore = 0, image_z = 0;
};
std::vector<TopPore> top_pores(const PoreNetwork& net);

}  // namespace rodperc::pores
