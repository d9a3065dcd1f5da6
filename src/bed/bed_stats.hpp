#pragma once
// Structure of a bed (docs/physics.md section 5): packing fraction, g(r), nearest-neighbour gaps,
// largest overlap. Periodic minimum image; works for polydisperse beds (gaps use the two
// diameters). Lengths in d_L.
#include <vector>

#include "bed/bed.hpp"

namespace rodperc {

struct BedStats {
  std::size_t n = 0;
  double phi = 0;
  PeriodicBox box;

  // g(r) of the centres, bins of width r_max / bins; r_max is clamped to half the smallest
  // box side (beyond it the minimum image double-counts).
  double r_max = 0;
  std::vector<double> g_r_centres, g_r;
  double g_peak_r = 0;  // bin centre of the highest g(r) (the contact peak of a dense bed)
  double g_peak = 0;

  // Per sphere: gap to its nearest neighbour by surface distance,
  // gap = |r_ij| - (d_i + d_j) / 2 (negative: overlap), and nearest centre distance.
  std::vector<double> nn_gap, nn_distance;
  double median_nn_gap = 0, median_nn_distance = 0;
  // Histogram of nn_gap: bins equal bins of width gap_hist_width from gap_hist_lo.
  double gap_hist_lo = 0, gap_hist_width = 0;
  std::vector<long> gap_hist;

  double max_overlap = 0;  // max over pairs of -gap, 0 if no pair overlaps
  long overlapping_pairs = 0;
};

// Throws InputError for an empty bed, a non-positive box, r_max_d_L <= 0 or bins < 1.
BedStats compute_bed_stats(const Bed& bed, double r_max_d_L = 4.0, int bins = 200);

}  // namespace rodperc
