#pragma once
// The statistics of percolating rods (docs/physics.md sections 7-8), kept apart from the
// integrator as an analyzer. A percolating sample must come before the rod's arrest, which is
// known only when the rod's integration ends; so each rod's samples are buffered (plain data,
// reused from rod to rod) and `commit_before` adds those taken before t_arrest to the rod's
// own sums (RodResult::perc, from zero), in sample order; a task's sums are those of its rods
// added in rod order (combine_rods), so that a task run in blocks of rods sums the same. The
// additions, and the draws of the contact-point reservoir, happen in the same order as if each
// sample had been added at once: a rod with no sample after its arrest contributes bitwise what it
// would have without the buffer.
#include <cstdint>
#include <vector>

#include "core/random.hpp"
#include "dem/rod_view.hpp"
#include "dem/task.hpp"

namespace rodperc {

class PercolatingSampler {
 public:
  PercolatingSampler(double I_perp_m_L_d_L2, int contact_sample_per_rod)
      : I_perp_(I_perp_m_L_d_L2), reservoir_size_(contact_sample_per_rod) {}

  void begin_rod() {
    samples_.clear();
    contact_bins_.clear();
    contact_n_.clear();
  }

  // One percolating sample at time t [T] (the caller decides that it is one).
  void add(double t_T, const RodState& s, double theta_deg, const RodView& view);

  // Adds the samples with t < t_arrest_T to `perc`, and this rod's bounded random sample of
  // contact points (stream (seed, ContactSample, rod)) to `contact_points`.
  void commit_before(double t_arrest_T, std::uint64_t seed, std::int64_t rod,
                     PercolatingStats& perc, std::vector<float>& contact_points);

  std::size_t buffered_samples() const { return samples_.size(); }

 private:
  struct Sample {
    double t_T;
    int theta_bin;
    int contacts;  // entries in contact_bins_ / contact_n_ (x3)
    double v[3];
    double w2;
    double erot;  // m_L g d_L (with friction it counts the spin about the axis, I_par)
  };
  double I_perp_;
  int reservoir_size_;
  std::vector<Sample> samples_;
  std::vector<int> contact_bins_;  // contact polar-angle bin per contact
  std::vector<float> contact_n_;   // contact normal per contact (x, y, z)
  std::vector<float> reservoir_;
};

// Histogram bin of x in [lo, hi) with `bins` bins, clamped at both ends.
inline int histogram_bin(double x, double lo, double hi, int bins) {
  int b = static_cast<int>((x - lo) / (hi - lo) * bins);
  return b < 0 ? 0 : (b >= bins ? bins - 1 : b);
}

}  // namespace rodperc
