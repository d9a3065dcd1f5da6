#pragma once
// The bodies the one rod step (src/dem/rod_step.hpp) moves, as policies on any lane type: each
// owns its rotational degrees of freedom, the cached rotation of one step (RodLanes::rot), its
// angular half kick and its exact free rotation. Velocity Verlet in MercuryDPM's order around
// them is the step's (docs/physics.md section 4). Internal linkage: one copy per instruction set.
#include <cmath>

#include "dem/lane_ops.hpp"
#include "dem/rod_lanes.hpp"

namespace rodperc {
namespace {

// cos(a) and sin(a)/|w| of the angle a = |w| dt for the lanes of m (w2 = |w|^2 > 0 there), into
// rot[c_slot] and rot[s_slot]. Taylor to a^6 below a^2 = 1e-4 (exact to round-off, and far
// cheaper than sin/cos), else the functions lane by lane.
template <class O>
void rotation_coefficients(RodLanes& L, const LaneParams& P, const typename O::M& m,
                           const typename O::B& w2, int c_slot, int s_slot) {
  using B = typename O::B;
  const B dt(P.dt);
  const B a2 = w2 * dt * dt;
  const B one(1.0);
  const B c = one - a2 * (B(0.5) - a2 * (B(1.0 / 24.0) - a2 * B(1.0 / 720.0)));
  const B s = dt * (one - a2 * (B(1.0 / 6.0) - a2 * (B(1.0 / 120.0) - a2 * B(1.0 / 5040.0))));
  O::st(L.rot[c_slot], O::select(m, c, O::ld(L.rot[c_slot])));
  O::st(L.rot[s_slot], O::select(m, s, O::ld(L.rot[s_slot])));
  alignas(64) double w2l[kMaxLanes];
  O::st(w2l, w2);
  const auto big = m & !(a2 < B(1e-4));
  for (unsigned bits = O::lane_bits(big); bits; bits &= bits - 1) {
    const int l = __builtin_ctz(bits);
    const double wn = std::sqrt(w2l[l]);
    L.rot[c_slot][l] = std::cos(wn * P.dt);
    L.rot[s_slot][l] = std::sin(wn * P.dt) / wn;
  }
}

// The straight rigid rod without friction (docs/physics.md section 4): every force passes
// through the axis, so omega stays normal to u, I_perp is the only inertia and u turns about
// omega by |omega| dt.
template <class O>
struct LinearRodBody {
  using B = typename O::B;
  using M = typename O::M;

  // omega's rotation coefficients for the lanes of m.
  static void prepare(RodLanes& L, const LaneParams& P, const M& m) {
    const B wx = O::ld(L.w[0]), wy = O::ld(L.w[1]), wz = O::ld(L.w[2]);
    const B w2 = O::select(m, wx * wx + wy * wy + wz * wz, O::ld(L.rot[kRotW2]));
    O::st(L.rot[kRotW2], w2);
    rotation_coefficients<O>(L, P, m & (w2 > B(0.0)), w2, kRotC, kRotS);
  }
  // The first half kick of omega (the torque of the last evaluation), then its rotation.
  static void kick_first(RodLanes& L, const LaneParams& P, const M& m) {
    kick(L, P, m);
    prepare(L, P, m);
  }
  // The second half kick, then omega projected normal to u (removes the round-off spin a torque
  // kick leaves). The rotation coefficients are not refreshed: a lane with contacts takes the
  // first half kick of its next step, which computes them again.
  static void kick_second(RodLanes& L, const LaneParams& P, const M& m) {
    kick(L, P, m);
    const B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    const B nwx = O::ld(L.w[0]), nwy = O::ld(L.w[1]), nwz = O::ld(L.w[2]);
    const B wu = nwx * ux + nwy * uy + nwz * uz;
    O::st(L.w[0], O::select(m, nwx - wu * ux, nwx));
    O::st(L.w[1], O::select(m, nwy - wu * uy, nwy));
    O::st(L.w[2], O::select(m, nwz - wu * uz, nwz));
  }
  static void kick(RodLanes& L, const LaneParams& P, const M& m) {
    const B hi(P.hi);
    for (int c = 0; c < 3; ++c)
      O::st(L.w[c], O::select(m, O::ld(L.w[c]) + hi * O::ld(L.T[c]), O::ld(L.w[c])));
  }

  // The free rotation of one step, in registers: u turned about omega (cos rc, sin/|omega| rs),
  // renormalised by one Newton step for 1/sqrt(|u|^2) near 1 (error O((|u|^2 - 1)^2)).
  struct Turn {
    B rc, rs;
    M turning;
    bool any, all;
  };
  static Turn turn_of(const RodLanes& L, const LaneParams&) {
    const M t = O::ld(L.rot[kRotW2]) > B(0.0);
    return {O::ld(L.rot[kRotC]), O::ld(L.rot[kRotS]), t, O::any(t), O::all(t)};
  }
  static void turned(const B& ux, const B& uy, const B& uz, const B& wx, const B& wy, const B& wz,
                     const B& rc, const B& rs, B& nx, B& ny, B& nz) {
    const B cx = wy * uz - wz * uy;
    const B cy = wz * ux - wx * uz;
    const B cz = wx * uy - wy * ux;
    nx = ux * rc + cx * rs;
    ny = uy * rc + cy * rs;
    nz = uz * rc + cz * rs;
    const B q = B(0.5) * (B(3.0) - (nx * nx + ny * ny + nz * nz));
    nx = nx * q;
    ny = ny * q;
    nz = nz * q;
  }
  static void rotate(const Turn& t, B& ux, B& uy, B& uz, B& wx, B& wy, B& wz) {
    if (!t.any) return;
    B nx, ny, nz;
    turned(ux, uy, uz, wx, wy, wz, t.rc, t.rs, nx, ny, nz);
    if (t.all) {
      ux = nx;
      uy = ny;
      uz = nz;
      return;
    }
    ux = O::select(t.turning, nx, ux);
    uy = O::select(t.turning, ny, uy);
    uz = O::select(t.turning, nz, uz);
  }
  static constexpr bool kOmegaChanges = false;  // in free flight omega is constant
};

// The axisymmetric rod with friction (docs/physics.md section 4.1): all three angular
// components with I_perp and I_par, the angular momentum L = I_perp omega_perp + I_par omega_par
// u kicked by the torque, and between the kicks the exact torque-free motion of a symmetric
// top: u turns about the fixed L by |L| dt / I_perp, omega_par is constant, omega_perp = (L -
// I_par omega_par u) / I_perp.
template <class O>
struct SymmetricTopBody {
  using B = typename O::B;
  using M = typename O::M;

  // Caches L, its direction and the precession of one step for the lanes of m.
  static void prepare(RodLanes& L, const LaneParams& P, const M& m) {
    const B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    const B wx = O::ld(L.w[0]), wy = O::ld(L.w[1]), wz = O::ld(L.w[2]);
    const B wp = wx * ux + wy * uy + wz * uz;
    const B I(P.I_perp), Ip(P.I_par);
    const B Lx = I * (wx - wp * ux) + Ip * wp * ux;
    const B Ly = I * (wy - wp * uy) + Ip * wp * uy;
    const B Lz = I * (wz - wp * uz) + Ip * wp * uz;
    const B Lm = O::sqrt(Lx * Lx + Ly * Ly + Lz * Lz);
    O::st(L.rot[kTopWPar], O::select(m, wp, O::ld(L.rot[kTopWPar])));
    O::st(L.rot[kTopL + 0], O::select(m, Lx, O::ld(L.rot[kTopL + 0])));
    O::st(L.rot[kTopL + 1], O::select(m, Ly, O::ld(L.rot[kTopL + 1])));
    O::st(L.rot[kTopL + 2], O::select(m, Lz, O::ld(L.rot[kTopL + 2])));
    O::st(L.rot[kTopLMag], O::select(m, Lm, O::ld(L.rot[kTopLMag])));
    const M spinning = m & (Lm > B(0.0));
    if (!O::any(spinning)) return;
    O::st(L.rot[kTopE + 0], O::select(spinning, Lx / Lm, O::ld(L.rot[kTopE + 0])));
    O::st(L.rot[kTopE + 1], O::select(spinning, Ly / Lm, O::ld(L.rot[kTopE + 1])));
    O::st(L.rot[kTopE + 2], O::select(spinning, Lz / Lm, O::ld(L.rot[kTopE + 2])));
    // Precession rate |L| / I_perp: cos and sin of the angle over one step.
    const B Om = Lm * B(P.inv_I_perp);
    rotation_coefficients<O>(L, P, spinning, Om * Om, kTopC, kTopS);
    O::st(L.rot[kTopS], O::select(spinning, O::ld(L.rot[kTopS]) * Om, O::ld(L.rot[kTopS])));
  }
  static void kick_first(RodLanes& L, const LaneParams& P, const M& m) {
    kick(L, P, m);
    prepare(L, P, m);
  }
  // The cached rotation is not refreshed: a lane with contacts takes the first half kick of its
  // next step, which computes it again.
  static void kick_second(RodLanes& L, const LaneParams& P, const M& m) { kick(L, P, m); }
  // L += dt/2 T: omega_par += dt/2 T_par / I_par, omega_perp += dt/2 T_perp / I_perp.
  static void kick(RodLanes& L, const LaneParams& P, const M& m) {
    const B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    const B Tx = O::ld(L.T[0]), Ty = O::ld(L.T[1]), Tz = O::ld(L.T[2]);
    const B tp = Tx * ux + Ty * uy + Tz * uz;
    const B hd(P.half_dt), iI(P.inv_I_perp), iIp(P.inv_I_par);
    const B T[3] = {Tx, Ty, Tz}, u[3] = {ux, uy, uz};
    for (int c = 0; c < 3; ++c) {
      const B w = O::ld(L.w[c]);
      O::st(L.w[c], O::select(m, w + hd * ((T[c] - tp * u[c]) * iI + tp * u[c] * iIp), w));
    }
  }

  struct Turn {
    B ex, ey, ez, Lx, Ly, Lz, rc, rs, wp, Ip, iI;
    M turning;
    bool any, all;
  };
  static Turn turn_of(const RodLanes& L, const LaneParams& P) {
    const M t = O::ld(L.rot[kTopLMag]) > B(0.0);
    return {O::ld(L.rot[kTopE + 0]),
            O::ld(L.rot[kTopE + 1]),
            O::ld(L.rot[kTopE + 2]),
            O::ld(L.rot[kTopL + 0]),
            O::ld(L.rot[kTopL + 1]),
            O::ld(L.rot[kTopL + 2]),
            O::ld(L.rot[kTopC]),
            O::ld(L.rot[kTopS]),
            O::ld(L.rot[kTopWPar]),
            B(P.I_par),
            B(P.inv_I_perp),
            t,
            O::any(t),
            O::all(t)};
  }
  // u turned about e by the cached angle (Rodrigues), one Newton step to |u| = 1, and omega
  // from the conserved L and omega_par with the new axis.
  static void rotate(const Turn& t, B& ux, B& uy, B& uz, B& wx, B& wy, B& wz) {
    if (!t.any) return;
    const B eu = t.ex * ux + t.ey * uy + t.ez * uz;
    const B cx = t.ey * uz - t.ez * uy;
    const B cy = t.ez * ux - t.ex * uz;
    const B cz = t.ex * uy - t.ey * ux;
    const B k1 = eu * (B(1.0) - t.rc);
    B nx = ux * t.rc + cx * t.rs + t.ex * k1;
    B ny = uy * t.rc + cy * t.rs + t.ey * k1;
    B nz = uz * t.rc + cz * t.rs + t.ez * k1;
    const B q = B(0.5) * (B(3.0) - (nx * nx + ny * ny + nz * nz));
    nx = nx * q;
    ny = ny * q;
    nz = nz * q;
    const B nwx = t.wp * nx + (t.Lx - t.Ip * t.wp * nx) * t.iI;
    const B nwy = t.wp * ny + (t.Ly - t.Ip * t.wp * ny) * t.iI;
    const B nwz = t.wp * nz + (t.Lz - t.Ip * t.wp * nz) * t.iI;
    if (t.all) {
      ux = nx;
      uy = ny;
      uz = nz;
      wx = nwx;
      wy = nwy;
      wz = nwz;
      return;
    }
    ux = O::select(t.turning, nx, ux);
    uy = O::select(t.turning, ny, uy);
    uz = O::select(t.turning, nz, uz);
    wx = O::select(t.turning, nwx, wx);
    wy = O::select(t.turning, nwy, wy);
    wz = O::select(t.turning, nwz, wz);
  }
  static constexpr bool kOmegaChanges = true;  // omega precesses about L in free flight
};

}  // namespace
}  // namespace rodperc
