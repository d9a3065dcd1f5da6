#include "dem/task.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rodperc {

void PercolatingStats::add(const PercolatingStats& o) {
  samples += o.samples;
  for (int i = 0; i < kThetaBins; ++i) {
    theta_hist[i] += o.theta_hist[i];
    vz_sum_by_theta_V[i] += o.vz_sum_by_theta_V[i];
  }
  for (int i = 0; i < kContactAngleBins; ++i) contact_angle_hist[i] += o.contact_angle_hist[i];
  Z_sum += o.Z_sum;
  samples_in_contact += o.samples_in_contact;
  for (int i = 0; i < 3; ++i) {
    v_sum[i] += o.v_sum[i];
    v2v_sum[i] += o.v2v_sum[i];
  }
  for (int i = 0; i < 6; ++i) vv_sum[i] += o.vv_sum[i];
  v4_sum += o.v4_sum;
  omega2_sum += o.omega2_sum;
  Erot2_sum += o.Erot2_sum;
}

void combine_rods(TaskResult& r, double dt_T) {
  r.perc = PercolatingStats{};
  r.steps = 0;
  r.rod_steps = 0;
  for (const RodResult& rod : r.rods) {
    r.perc.add(rod.perc);
    r.steps = std::max(r.steps, rod.steps);
    r.rod_steps += rod.steps;
  }
  r.t_reached_T = static_cast<double>(r.steps) * dt_T;
}

int TaskResult::trapped_count() const {
  int c = 0;
  for (const auto& r : rods) c += r.trapped ? 1 : 0;
  return c;
}

int TaskResult::arrested_count() const {
  int c = 0;
  for (const auto& r : rods) c += r.arrested ? 1 : 0;
  return c;
}

int TaskResult::caged_count() const {
  int c = 0;
  for (const auto& r : rods) c += r.caged ? 1 : 0;
  return c;
}

int TaskResult::unpaused_count() const {
  int c = 0;
  for (const auto& r : rods) c += r.unpaused ? 1 : 0;
  return c;
}

double TaskResult::trap_depth_mean_d_L() const {
  double s = 0.0;
  int c = 0;
  for (const auto& r : rods) {
    if (r.trapped) {
      s += r.trap_depth_d_L;
      ++c;
    }
  }
  return c ? s / c : std::numeric_limits<double>::quiet_NaN();
}

double TaskResult::v_rms_V() const {
  const double N = static_cast<double>(perc.samples);
  if (N <= 0) return std::numeric_limits<double>::quiet_NaN();
  double m2 = 0.0;
  for (int i = 0; i < 3; ++i) m2 += perc.v_sum[i] * perc.v_sum[i];
  const double tr = perc.vv_sum[0] + perc.vv_sum[1] + perc.vv_sum[2];
  return std::sqrt(std::fmax(0.0, tr / N - m2 / (N * N)));
}

double TaskResult::omega_rms_T() const {
  const double N = static_cast<double>(perc.samples);
  if (N <= 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(perc.omega2_sum / N);
}

// K_tra = M |v - m|^2 / 2 with m the mean velocity. E|v - m|^4 from raw moments:
// |v-m|^2 = |v|^2 - 2 v.m + |m|^2, so E|v-m|^4 = E|v|^4 - 4 E[|v|^2 v].m + 4 m^T E[v v^T] m
//   + 2|m|^2 E|v|^2 - 4|m|^2 E[v].m + |m|^4.
double TaskResult::Krot_over_Ktra() const {
  const double N = static_cast<double>(perc.samples);
  if (N <= 0) return std::numeric_limits<double>::quiet_NaN();
  const double m[3] = {perc.v_sum[0] / N, perc.v_sum[1] / N, perc.v_sum[2] / N};
  const double C[3][3] = {{perc.vv_sum[0], perc.vv_sum[3], perc.vv_sum[4]},
                          {perc.vv_sum[3], perc.vv_sum[1], perc.vv_sum[5]},
                          {perc.vv_sum[4], perc.vv_sum[5], perc.vv_sum[2]}};
  const double m2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
  double v2vm = 0, mCm = 0, vm = 0;
  for (int i = 0; i < 3; ++i) {
    v2vm += perc.v2v_sum[i] / N * m[i];
    vm += perc.v_sum[i] / N * m[i];
    for (int j = 0; j < 3; ++j) mCm += m[i] * C[i][j] / N * m[j];
  }
  const double Ev2 = (C[0][0] + C[1][1] + C[2][2]) / N;
  const double E4 = perc.v4_sum / N - 4 * v2vm + 4 * mCm + 2 * m2 * Ev2 - 4 * m2 * vm + m2 * m2;
  const double M = geometry.M_m_L;
  const double Ktra_rms = 0.5 * M * std::sqrt(std::fmax(0.0, E4));
  const double Krot_rms = std::sqrt(perc.Erot2_sum / N);
  return Ktra_rms > 0 ? Krot_rms / Ktra_rms : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace rodperc
