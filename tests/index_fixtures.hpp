#pragma once
// Synthetic tasks whose answers are known, for the index tests (test_index_fits.cpp,
// test_index_cli.cpp): rods that fall at their own speed, decelerate as stopping_model says and
// stop at an exponentially distributed depth, and a small synthetic R = 7 campaign.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "dem/percolation_run.hpp"
#include "geometry/rod_geometry.hpp"
#include "index/stopping.hpp"

namespace rodperc::testing {

struct Synth {
  double v = 0.2;            // mean percolation speed [V]
  double v_spread = 0.03;    // rod-to-rod spread
  double lambda = INFINITY;  // trap depths ~ Exp(lambda); infinite: nobody traps
  double t_d = 4, k = 1;     // deceleration before the trap (stopping_model)
  double noise = 0.01;  // per-sample noise on z [d_L] while the rod moves (at rest it is still)
  double detection_lag_T = 0;  // trap time - arrest time
};

// A task whose rods enter at t ~ 0.3 T, fall at their own speed, and (when their drawn depth
// is reached before t_end) decelerate as stopping_model says and stop there.
inline TaskResult synthetic_task(double R, double Lstar, std::uint64_t seed, int rods, double t_end,
                                 const Synth& s, std::mt19937_64& rng) {
  TaskResult r;
  r.input.size_ratio = R;
  r.input.A = Lstar * R;
  r.input.n = auto_constituents(r.input.A);
  r.input.seed = seed;
  r.input.run.n_rods = rods;
  r.input.run.t_end_T = t_end;
  r.input.run.sample_dt_T = 0.1;
  r.geometry = task_geometry(r.input);
  r.input.n = r.geometry.n;
  const TaskSampling smp = task_sampling(r.input.run, r.geometry);
  const int ns = smp.n_samples;
  r.n_samples = ns;
  r.rods.resize(rods);
  r.traj_z_d_L.assign(static_cast<std::size_t>(rods) * ns, 0.f);
  r.traj_theta_deg = r.traj_vz_V = r.traj_z_d_L;
  std::normal_distribution<double> nv(s.v, s.v_spread), nz(0, s.noise);
  std::uniform_real_distribution<double> ue(0.2, 0.4);
  std::exponential_distribution<double> ex(std::isfinite(s.lambda) ? 1.0 / s.lambda : 1.0);
  for (int i = 0; i < rods; ++i) {
    RodResult& rr = r.rods[i];
    for (double& a : rr.contact_polar_trap_deg) a = NAN;
    const double te = ue(rng), v = std::fmax(0.05, nv(rng));
    rr.entry_time_T = te;
    const double D = std::isfinite(s.lambda) ? ex(rng) : INFINITY;
    const double sd = v * s.t_d / (s.k + 1);
    const double before =
        D >= sd ? s.t_d + (D - sd) / v : s.t_d * std::pow(D / sd, 1.0 / (s.k + 1));
    const double t_trap = te + before;
    const bool trapped = std::isfinite(D) && t_trap + 2.0 < t_end;
    for (int j = 0; j < ns; ++j) {
      const double t = j * smp.interval_T;
      double z;
      if (t < te)
        z = 0.2;
      else if (!std::isfinite(D))
        z = -v * (t - te);
      else if (t < t_trap)
        z = -D + index::stopping_model(t - t_trap, v, s.t_d, s.k);
      else
        z = -D;
      if (t >= te && !(trapped && t >= t_trap)) z += nz(rng);
      r.traj_z_d_L[static_cast<std::size_t>(i) * ns + j] = static_cast<float>(z);
    }
    if (trapped) {
      rr.trapped = 1;
      rr.arrested = 1;
      rr.arrest_time_T = t_trap;
      rr.arrest_depth_d_L = D;
      rr.trap_time_T = t_trap + s.detection_lag_T;  // the detector fires after the rod has stopped
      rr.trap_depth_d_L = D;
      rr.Z_trap = 5;
      rr.distinct_trap = 4;
      rr.theta_trap_deg = 45;
    }
    rr.final_z_d_L = r.traj_z_d_L[static_cast<std::size_t>(i) * ns + ns - 1];
  }
  r.t_reached_T = t_end;
  return r;
}

struct Campaign {
  std::vector<TaskResult> results;
};
// R = 7: lambda(L*) = 1.1/(L* - 0.52) at trapping lengths, a passing L* = 0.43; two seeds each.
inline const Campaign& campaign() {
  static const Campaign c = [] {
    Campaign k;
    std::mt19937_64 rng(2024);
    for (double L : {0.43, 0.6, 0.65, 0.71, 0.86, 1.0}) {
      for (std::uint64_t seed : {1, 2}) {
        Synth s;
        s.lambda = L < 0.5 ? INFINITY : 1.1 / (L - 0.52);
        k.results.push_back(synthetic_task(7, L, seed, 400, 160, s, rng));
      }
    }
    return k;
  }();
  return c;
}

}  // namespace rodperc::testing
