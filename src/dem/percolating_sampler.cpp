#include "dem/percolating_sampler.hpp"

#include <cmath>
#include <numbers>

namespace rodperc {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}

void PercolatingSampler::add(double t_T, const RodState& s, double theta_deg, const RodView& view) {
  Sample smp;
  smp.t_T = t_T;
  smp.theta_bin = histogram_bin(theta_deg, 0, 90, kThetaBins);
  smp.contacts = 0;
  for (int c = 0; c < 3; ++c) smp.v[c] = s.v[c];
  smp.w2 = s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2];
  smp.erot = view.friction() ? view.rotational_energy() : 0.5 * I_perp_ * smp.w2;
  view.for_each_contact([&](const Contact& c) {
    ++smp.contacts;
    const double polar = std::acos(std::fmax(-1.0, std::fmin(1.0, c.n[2]))) * kRadToDeg;
    contact_bins_.push_back(histogram_bin(polar, 0, 180, kContactAngleBins));
    for (int a = 0; a < 3; ++a) contact_n_.push_back(static_cast<float>(c.n[a]));
  });
  samples_.push_back(smp);
}

void PercolatingSampler::commit_before(double t_arrest_T, std::uint64_t seed, std::int64_t rod,
                                       PercolatingStats& ps, std::vector<float>& contact_points) {
  RandomStream rng(seed, StreamKind::ContactSample, static_cast<std::uint64_t>(rod));
  const std::int64_t k = reservoir_size_;
  std::int64_t seen = 0;
  reservoir_.clear();
  std::size_t ci = 0;  // first contact of the current sample
  for (const Sample& smp : samples_) {
    if (!(smp.t_T < t_arrest_T)) break;  // samples are in time order
    ++ps.samples;
    ++ps.theta_hist[smp.theta_bin];
    ps.vz_sum_by_theta_V[smp.theta_bin] += smp.v[2];
    const double vx = smp.v[0], vy = smp.v[1], vz = smp.v[2];
    const double v2 = vx * vx + vy * vy + vz * vz;
    ps.v_sum[0] += vx;
    ps.v_sum[1] += vy;
    ps.v_sum[2] += vz;
    ps.vv_sum[0] += vx * vx;
    ps.vv_sum[1] += vy * vy;
    ps.vv_sum[2] += vz * vz;
    ps.vv_sum[3] += vx * vy;
    ps.vv_sum[4] += vx * vz;
    ps.vv_sum[5] += vy * vz;
    ps.v2v_sum[0] += v2 * vx;
    ps.v2v_sum[1] += v2 * vy;
    ps.v2v_sum[2] += v2 * vz;
    ps.v4_sum += v2 * v2;
    const double erot = smp.erot;
    ps.omega2_sum += smp.w2;
    ps.Erot2_sum += erot * erot;
    for (int c = 0; c < smp.contacts; ++c, ++ci) {
      ++ps.contact_angle_hist[contact_bins_[ci]];
      // Reservoir sampling (Algorithm R), per rod so that the sample is rank-independent.
      const std::int64_t slot =
          seen < k ? seen
                   : static_cast<std::int64_t>(rng.uniform() * static_cast<double>(seen + 1));
      ++seen;
      if (slot < k) {
        if (static_cast<std::size_t>(3 * slot) >= reservoir_.size())
          reservoir_.resize(3 * (slot + 1));
        for (int a = 0; a < 3; ++a) reservoir_[3 * slot + a] = contact_n_[3 * ci + a];
      }
    }
    ps.Z_sum += smp.contacts;
    ps.samples_in_contact += smp.contacts > 0;
  }
  contact_points.insert(contact_points.end(), reservoir_.begin(), reservoir_.end());
}

}  // namespace rodperc
