#pragma once
// Rods started inside the bed for the benchmarks (the percolating phase without the fall):
// uniform x, y, depth 2..Lz-1 d_L, isotropic axis, at rest, rejecting any overlap with the bed
// (minimum image). Deterministic in the rod index.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "bed/bed.hpp"
#include "core/random.hpp"
#include "dem/rod_state.hpp"
#include "dem/task.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc::bench {

// A benchmark case (R, L*, n) as a task of `rods` rods run to t_end_T; never_freeze: no rod is
// ever frozen, so every rod-step is percolation work.
inline TaskInput percolating_case(double R, double Lstar, int n, int rods, double t_end_T,
                                  bool never_freeze) {
  TaskInput in;
  in.size_ratio = R;
  in.A = Lstar * R;
  in.n = n;
  in.run.n_rods = rods;
  in.run.t_end_T = t_end_T;
  if (never_freeze) in.run.confirm_window_T = 1e9;
  return in;
}

inline RodState inside_bed(const Bed& bed, const RodGeometry& g, std::int64_t rod) {
  RandomStream rs(12345, StreamKind::Rod, static_cast<std::uint64_t>(rod));
  for (;;) {
    RodState s;
    s.r[0] = rs.uniform() * bed.box.Lx_d_L;
    s.r[1] = rs.uniform() * bed.box.Ly_d_L;
    s.r[2] = -2.0 - rs.uniform() * (bed.box.Lz_d_L - 3.0);
    rs.unit_vector(s.u[0], s.u[1], s.u[2]);
    bool clear = true;
    double reach_axis = 0;  // farthest constituent centre from the rod centre
    for (double off : g.offsets_d_L) reach_axis = std::max(reach_axis, std::fabs(off));
    for (std::size_t j = 0; j < bed.size() && clear; ++j) {
      {  // exact early out: no constituent can touch a sphere this far from the centre
        double c[3] = {s.r[0] - bed.x[j], s.r[1] - bed.y[j], s.r[2] - bed.z[j]};
        c[0] = PeriodicBox::min_image(c[0], bed.box.Lx_d_L);
        c[1] = PeriodicBox::min_image(c[1], bed.box.Ly_d_L);
        c[2] = PeriodicBox::min_image(c[2], bed.box.Lz_d_L);
        const double far = reach_axis + 0.5 * (g.d_S_d_L + bed.d[j]) + 1e-9;
        if (c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > far * far) continue;
      }
      for (double off : g.offsets_d_L) {
        double d[3] = {s.r[0] + off * s.u[0] - bed.x[j], s.r[1] + off * s.u[1] - bed.y[j],
                       s.r[2] + off * s.u[2] - bed.z[j]};
        d[0] = PeriodicBox::min_image(d[0], bed.box.Lx_d_L);
        d[1] = PeriodicBox::min_image(d[1], bed.box.Ly_d_L);
        d[2] = PeriodicBox::min_image(d[2], bed.box.Lz_d_L);
        const double reach = 0.5 * (g.d_S_d_L + bed.d[j]);
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach) clear = false;
      }
    }
    if (clear) return s;
  }
}

}  // namespace rodperc::bench
