#pragma once
// The one rod step: velocity Verlet in MercuryDPM's order (half kick, drift and free rotation,
// forces with the half-step velocities, half kick; docs/physics.md section 4) for a block of rods
// held in RodLanes, written once for every lane type O (src/dem/lane_ops.hpp: a vector register
// of rods, or one rod), normal law Law (src/dem/contact_law.hpp), friction or not, and body Body
// (src/dem/rod_body.hpp). Compiled once per instruction set by rod_step_<isa>.cpp with
// -ffp-contract=off (no fused multiply-add), so every lane rounds as a lone rod does; lanes that
// would not take a branch keep their values through select(), so a lane's bits never depend on
// the lanes beside it. Everything here has internal linkage (anonymous namespace): each
// translation unit keeps its own copy, built for its own instruction set.
#include <cmath>
#include <cstdint>

#include "dem/contact_law.hpp"
#include "dem/lane_ops.hpp"
#include "dem/rod_body.hpp"
#include "dem/rod_lanes.hpp"

namespace rodperc {
namespace {

// The constituents k_lo..k_hi with s_k in [a, b] widened by kRangeMargin_d_L (uniform pitch).
// The margin covers the round-off between the range formula and the overlap test's d^2 (a few
// ulp of |X - r|^2 <= 2 d_L^2, so the range is off by at most ~1e-7 d_L when reach^2 - perp^2
// is near 0) and s_k's deviation from s_0 + k pitch (< 1e-9 pitch, as RodBlock checks).
// Skipping changes nothing but the work. NaN must not reach a conversion to int (it gives the
// full range): a lane gone NaN is caught by RodRun.
constexpr double kRangeMargin_d_L = 1e-6;
inline void constituents_within(const LaneParams& P, double a, double b, int& k_lo, int& k_hi) {
  const double last = P.n - 1.0;
  a = (a - kRangeMargin_d_L - P.s_k[0]) * P.inv_pitch;
  b = (b + kRangeMargin_d_L - P.s_k[0]) * P.inv_pitch;
  k_lo = a > 0.0 ? (a < last ? static_cast<int>(std::ceil(a)) : P.n - 1) : 0;   // NaN: 0
  k_hi = b < last ? (b > 0.0 ? static_cast<int>(std::floor(b)) : 0) : P.n - 1;  // NaN: n-1
  if (a > last) k_lo = P.n;  // beyond the last constituent: none
  if (b < 0.0) k_hi = -1;    // before the first: none
}

// Time [T] until a gap (>= 0, margin included) can close when it shrinks at most at `speed`
// and gravity adds g t^2 / 2.
inline double tau_isotropic(double gap, double speed, double g) {
  if (g > 0) return 2.0 * gap / (speed + std::sqrt(speed * speed + 2.0 * g * gap));
  return speed > 0 ? gap / speed : 1e6;
}

// Free flight of lane l (no contact at this evaluation): how many steps no contact can begin.
// Two bounds per candidate, the larger holds: isotropic (its clearance against the largest
// speed of any constituent, |v| + h |omega|) and directional, per constituent k: |x_k(t) - X| >=
// d_k + (x_k(t) - x_k(0)).n_k (Cauchy-Schwarz, n_k the unit vector from X to x_k), and x_k moves
// by v t - g t^2/2 z (the half-step lag: g dt) and at most |s_k| |omega| t by the rotation
// (|du/dt| <= |omega|, and |omega| is constant in free flight for both bodies), so
//   |x_k(t) - X| - reach >= gap_k + (v.n_k - |s_k| |omega| - g dt) t - g t^2 / 2.
// A rod leaving a contact moves away from that sphere: the isotropic bound alone would replan
// every few steps. Only the number of skipped contact searches depends on the plan: a free step
// is bitwise a full step without contacts, and the candidate list is exact either way. Scalar,
// lane by lane: usually one lane plans, and a vector of square roots and divisions for one lane
// costs more than the scalar ones.
inline double plan_free_flight(const RodLanes& L, const LaneParams& P, int l) {
  auto norm = [](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); };
  const double rx = L.r[0][l], ry = L.r[1][l], rz = L.r[2][l];
  const double ux = L.u[0][l], uy = L.u[1][l], uz = L.u[2][l];
  const double vx = L.v[0][l], vy = L.v[1][l], vz = L.v[2][l];
  const double dr = norm(rx - L.r0[0][l], ry - L.r0[1][l], rz - L.r0[2][l]);
  const double du = norm(ux - L.u0[0][l], uy - L.u0[1][l], uz - L.u0[2][l]);
  const double h = P.half_axis, g = P.gravity_abs, g_dt = g * P.dt;
  const double spin = norm(L.w[0][l], L.w[1][l], L.w[2][l]);
  const double speed = norm(vx, vy, vz) + h * spin + g_dt;
  // Spheres outside the list: skin - (|dr| + h |du|) away, isotropic (0.9: round-off margin).
  const double room = P.skin - dr - h * du;
  double tau = room > 0 ? tau_isotropic(0.9 * room, speed, g) : 0.0;
  // A sphere (constituent) can only lower tau if it is nearer than reach + `extra`, the gap
  // the isotropic bound closes in tau: the tests below need no square root or division.
  auto extra_of = [&](double t) { return (speed * t + 0.5 * g * t * t) / 0.9; };
  double extra = extra_of(tau);
  // Nearest candidates first (capsule distance^2 from the axis segment): once one is beyond
  // reach + extra, so are the rest, and extra only shrinks as tau does.
  const int nc = static_cast<int>(L.n_cand[l]);
  constexpr int kSorted = 64;
  double p2s[kSorted];
  int order[kSorted];
  const int ns = nc < kSorted ? nc : kSorted;
  for (int i = 0; i < nc; ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * kMaxLanes + l;
    const double dx = L.cx[o] - rx, dy = L.cy[o] - ry, dz = L.cz[o] - rz;
    const double t0 = dx * ux + dy * uy + dz * uz;
    const double t = t0 < -h ? -h : (h < t0 ? h : t0);
    const double px = dx - t * ux, py = dy - t * uy, pz = dz - t * uz;
    const double p2 = px * px + py * py + pz * pz;
    if (i >= kSorted) {  // beyond the sorted ones: bounded isotropically here
      const double c = std::sqrt(p2) - L.reach[o];
      const double ti = c > 0 ? tau_isotropic(0.9 * c, speed, g) : 0.0;
      tau = ti < tau ? ti : tau;
      continue;
    }
    int j = i;  // insertion sort: a few candidates
    for (; j > 0 && p2s[j - 1] > p2; --j) {
      p2s[j] = p2s[j - 1];
      order[j] = order[j - 1];
    }
    p2s[j] = p2;
    order[j] = i;
  }
  extra = extra_of(tau);
  // Below 1.5 steps the plan is 0 steps whatever the rest gives (tau only falls; below 2 in
  // exact arithmetic, 1.5 so that the rounding of tau / dt cannot reach 2): stop there.
  const double tau_zero = 1.5 * P.dt;
  for (int r = 0; r < ns && tau >= tau_zero; ++r) {
    const int i = order[r];
    const std::size_t o = static_cast<std::size_t>(i) * kMaxLanes + l;
    const double dx = L.cx[o] - rx, dy = L.cy[o] - ry, dz = L.cz[o] - rz;
    const double reach = L.reach[o];
    const double p2 = p2s[r];
    const double lim = reach + extra, lim2 = lim * lim;
    if (!(p2 < lim2)) {
      // Sorted by p2, but reach differs between spheres: stop only once no larger reach
      // could bring a later one within reach + extra.
      if (!(p2 < (P.max_reach + extra) * (P.max_reach + extra))) break;
      continue;
    }
    const double clearance = std::sqrt(p2) - reach;
    const double tau_iso = clearance > 0 ? tau_isotropic(0.9 * clearance, speed, g) : 0.0;
    double tau_dir = 1e300;  // over the constituents near enough to matter (others: >= tau)
    int k_lo = 0, k_hi = P.n - 1;
    if (P.pitch > 0) {  // only |s_k - t0| < sqrt(lim^2 - perp^2) can pass d2 < lim2
      const double t0 = dx * ux + dy * uy + dz * uz;
      const double w2 = lim2 - (dx * dx + dy * dy + dz * dz - t0 * t0);
      const double w = w2 > 0 ? std::sqrt(w2) : 0.0;
      constituents_within(P, t0 - w, t0 + w, k_lo, k_hi);
    }
    for (int k = k_lo; k <= k_hi; ++k) {
      const double s = P.s_k[k];
      const double ex = s * ux - dx, ey = s * uy - dy, ez = s * uz - dz;
      const double d2 = ex * ex + ey * ey + ez * ez;
      if (!(d2 < lim2)) continue;
      const double d = std::sqrt(d2);
      const double gap = 0.9 * (d - reach);
      double tk = 0.0;
      if (gap > 0) {
        const double a = (vx * ex + vy * ey + vz * ez) / d - std::fabs(s) * spin - g_dt;
        if (g > 0) {
          const double root = std::sqrt(a * a + 2.0 * g * gap);
          tk = a > 0 ? (a + root) / g : 2.0 * gap / (root - a);
        } else {
          tk = a < 0 ? gap / -a : 1e300;
        }
      }
      tau_dir = tk < tau_dir ? tk : tau_dir;
    }
    const double tau_i = tau_dir > tau_iso ? tau_dir : tau_iso;
    if (tau_i < tau) {
      tau = tau_i;
      extra = extra_of(tau);
    }
  }
  // One step less than the bound: the position is updated before the next force evaluation.
  const double q = tau / P.dt;
  const std::int64_t steps = static_cast<std::int64_t>(1e6 < q ? 1e6 : q) - 1;
  return steps > 0 ? static_cast<double>(steps) : 0.0;
}

// The one overlap test. For the lanes of e, every (candidate slot i, constituent k) pair in
// contact, in slot then constituent order: on_contact(i, k, s_k, m, ex, ey, ez, d, inv_d, reach)
// with m the lanes in contact, e = x_k - X_j and d = |e| (the unit normal from the bed sphere to
// the constituent is e / d, the overlap reach - d).
// Lane l0 of the arrays is lane 0 of O (a width-1 O reads one rod of a block). range: skip the
// constituents out of reach of a slot (constituents_within).
template <class O, class F>
inline void for_each_overlap(const RodLanes& L, const LaneParams& P, const typename O::M& e, int l0,
                             bool range, F&& on_contact) {
  using B = typename O::B;
  using M = typename O::M;
  const B zero(0.0);
  const B rx = O::ld(L.r[0] + l0), ry = O::ld(L.r[1] + l0), rz = O::ld(L.r[2] + l0);
  const B ux = O::ld(L.u[0] + l0), uy = O::ld(L.u[1] + l0), uz = O::ld(L.u[2] + l0);
  const B h(P.half_axis), mh(-P.half_axis);
  double most = 0;  // the slots the lanes of e use (the block's largest list pads the others)
  for (unsigned bits = O::lane_bits(e); bits; bits &= bits - 1) {
    const double nc = L.n_cand[l0 + __builtin_ctz(bits)];
    most = nc > most ? nc : most;
  }
  const int slots = static_cast<int>(most);
  for (int i = 0; i < slots; ++i) {
    const std::size_t o = static_cast<std::size_t>(i) * kMaxLanes + l0;
    const B dx = O::ld(L.cx + o) - rx, dy = O::ld(L.cy + o) - ry, dz = O::ld(L.cz + o) - rz;
    const B reach2 = O::ld(L.reach2 + o);
    const B t0 = dx * ux + dy * uy + dz * uz;
    const B t = O::select(t0 < mh, mh, O::select(h < t0, h, t0));  // std::clamp
    const B px = dx - t * ux, py = dy - t * uy, pz = dz - t * uz;
    const B clear2 = px * px + py * py + pz * pz - reach2;
    const M touch = e & O::not_ge(clear2, zero);  // the capsule filter
    if (!O::any(touch)) continue;
    const B reach = O::ld(L.reach + o);
    int k_lo = 0, k_hi = P.n - 1;
    if (range) {
      // d^2 = perp^2 + (s_k - t0)^2 with perp^2 = |X - r|^2 - t0^2: only |s_k - t0| <
      // sqrt(reach^2 - perp^2) can touch.
      const B dd = dx * dx + dy * dy + dz * dz;
      const B w = O::sqrt(O::max(reach2 - (dd - t0 * t0), B(0.0)));
      double a, b;
      O::lane_min_max(O::select(touch, t0 - w, B(1e300)), O::select(touch, t0 + w, B(-1e300)), a,
                      b);
      constituents_within(P, a, b, k_lo, k_hi);
    }
    for (int k = k_lo; k <= k_hi; ++k) {
      const B s(P.s_k[k]);
      const B ex = s * ux - dx, ey = s * uy - dy, ez = s * uz - dz;  // x_k - X_j
      const B d2 = ex * ex + ey * ey + ez * ez;
      const M m = touch & O::not_ge(d2, reach2);
      if (!O::any(m)) continue;
      B d, inv_d;
      // With 8 lanes a contact is usually one lane's, and a 512-bit square root and division
      // wait far longer than scalar ones: then one lane's values in scalar code, broadcast (the
      // same IEEE results).
      if constexpr (O::W == 8) {
        const unsigned bits = O::lane_bits(m);
        if ((bits & (bits - 1)) == 0) {
          alignas(64) double x[kMaxLanes];
          O::st(x, d2);
          const double dl = std::sqrt(x[__builtin_ctz(bits)]);
          d = B(dl);
          inv_d = B(1.0 / dl);
        } else {
          d = O::sqrt(d2);
          inv_d = B(1.0) / d;
        }
      } else {
        d = O::sqrt(d2);
        inv_d = B(1.0) / d;
      }
      on_contact(i, k, s, m, ex, ey, ez, d, inv_d, reach);
    }
  }
}

// The step of law Law (with the tangential law when kFriction) and body Body<O>.
template <class O, class Law, bool kFriction>
struct RodStep {
  using B = typename O::B;
  using M = typename O::M;
  using Body = std::conditional_t<kFriction, SymmetricTopBody<O>, LinearRodBody<O>>;
  static constexpr int W = O::W;

  static void st3(double (&p)[3][kMaxLanes], const B& x, const B& y, const B& z) {
    O::st(p[0], x);
    O::st(p[1], y);
    O::st(p[2], z);
  }

  // v += hm F on the lanes of m.
  static void kick_linear(RodLanes& L, const LaneParams& P, const M& m) {
    const B hm(P.hm);
    for (int c = 0; c < 3; ++c)
      O::st(L.v[c], O::select(m, O::ld(L.v[c]) + hm * O::ld(L.F[c]), O::ld(L.v[c])));
  }

  // The lanes of `entry` went below z = 0 at iteration `it` of a plain run.
  static void record_entry(RodLanes& L, const M& entry, std::int64_t it) {
    for (unsigned bits = O::lane_bits(entry); bits; bits &= bits - 1) {
      const int l = __builtin_ctz(bits);
      L.entered[l] = 1.0;
      L.entry_iter[l] = it;
    }
  }

  // A constituent centre moves by at most |dr| + h |du|; the list is exact while that stays
  // below the skin. Testing each half against skin/2 avoids two square roots per step.
  static void rebuild_if_needed(RodLanes& L, const LaneParams& P, const M& e) {
    const B dr0 = O::ld(L.r[0]) - O::ld(L.r0[0]), dr1 = O::ld(L.r[1]) - O::ld(L.r0[1]),
            dr2 = O::ld(L.r[2]) - O::ld(L.r0[2]);
    const B du0 = O::ld(L.u[0]) - O::ld(L.u0[0]), du1 = O::ld(L.u[1]) - O::ld(L.u0[1]),
            du2 = O::ld(L.u[2]) - O::ld(L.u0[2]);
    const double half = 0.5 * P.skin;
    const B lim2(half * half);
    const B h(P.half_axis);
    const M need = e & ((dr0 * dr0 + dr1 * dr1 + dr2 * dr2 > lim2) |
                        (h * h * (du0 * du0 + du1 * du1 + du2 * du2) > lim2));
    for (unsigned bits = O::lane_bits(need); bits; bits &= bits - 1)
      P.rebuild(P.ctx, __builtin_ctz(bits));
  }

  // The tangential force of one contact (docs/physics.md section 3.1, contact_law.hpp) on the
  // lanes of m, its spring updated in place. fn: the normal force; scale: Hertz's factor.
  static void tangential(RodLanes& L, const LaneParams& P, const M& m, std::size_t h, const B& nx,
                         const B& ny, const B& nz, const B& vtx, const B& vty, const B& vtz,
                         const B& fn, const B& scale, const B& prev, const B& now, bool initial,
                         B& ftx, B& fty, B& ftz, M& slide) {
    B xx = O::ld(L.hx + h), xy = O::ld(L.hy + h), xz = O::ld(L.hz + h);
    const B stamp = O::ld(L.hstamp + h);
    const M fresh = stamp != prev;  // not in contact at the previous evaluation: a new spring
    {
      // Rotate the spring into the current tangent plane, keeping its length.
      const B old2 = xx * xx + xy * xy + xz * xz;
      const B xn = xx * nx + xy * ny + xz * nz;
      B rx = xx - xn * nx, ry = xy - xn * ny, rz = xz - xn * nz;
      const B new2 = rx * rx + ry * ry + rz * rz;
      const M keep = new2 > B(0.0);
      const B sc = O::sqrt(old2 / new2);
      rx = O::select(keep, rx * sc, rx);
      ry = O::select(keep, ry * sc, ry);
      rz = O::select(keep, rz * sc, rz);
      const B zero(0.0);
      xx = O::select(fresh, zero, rx);
      xy = O::select(fresh, zero, ry);
      xz = O::select(fresh, zero, rz);
    }
    if (!initial) {
      const B dt(P.dt);
      xx = xx + vtx * dt;
      xy = xy + vty * dt;
      xz = xz + vtz * dt;
    }
    const B mkt(-P.k_t), gt(P.gamma_t);
    if constexpr (Law::kScaled) {
      ftx = scale * (mkt * xx - gt * vtx);
      fty = scale * (mkt * xy - gt * vty);
      ftz = scale * (mkt * xz - gt * vtz);
    } else {
      ftx = mkt * xx - gt * vtx;
      fty = mkt * xy - gt * vty;
      ftz = mkt * xz - gt * vtz;
    }
    const B ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const B limit = B(P.mu) * O::abs(fn);
    slide = m & (ft2 > limit * limit);
    if (O::any(slide)) {
      // Coulomb: the force at the limit, the spring set consistently with it.
      const B sc = limit / O::sqrt(ft2);
      const B ikt(P.inv_k_t);
      const B sx = ftx * sc, sy = fty * sc, sz = ftz * sc;
      B gx, gy, gz;  // the spring force alone: F_t (Hertz: over its scale) - dashpot
      if constexpr (Law::kScaled) {
        gx = sx / scale + gt * vtx;
        gy = sy / scale + gt * vty;
        gz = sz / scale + gt * vtz;
      } else {
        gx = sx + gt * vtx;
        gy = sy + gt * vty;
        gz = sz + gt * vtz;
      }
      xx = O::select(slide, -gx * ikt, xx);
      xy = O::select(slide, -gy * ikt, xy);
      xz = O::select(slide, -gz * ikt, xz);
      ftx = O::select(slide, sx, ftx);
      fty = O::select(slide, sy, fty);
      ftz = O::select(slide, sz, ftz);
    }
    O::st(L.hx + h, O::select(m, xx, O::ld(L.hx + h)));
    O::st(L.hy + h, O::select(m, xy, O::ld(L.hy + h)));
    O::st(L.hz + h, O::select(m, xz, O::ld(L.hz + h)));
    O::st(L.hstamp + h, O::select(m, now, stamp));
  }

  // The forces of the lanes of e at their state; unless `initial` (a rod's start) also the
  // contact run, the free-flight plans, the second half kick and the runaway check.
  static constexpr double kPlanBackoff = 4;
  static void evaluate(RodLanes& L, const LaneParams& P, const M& e, bool initial) {
    const B zero(0.0);
    B Fx = zero, Fy = zero, Fz = zero, Tx = zero, Ty = zero, Tz = zero;
    B Ftx = zero, Fty = zero, Ftz = zero, sliding = zero;
    B cnt = zero, max_alpha = zero;
    const B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    const B vx = O::ld(L.v[0]), vy = O::ld(L.v[1]), vz = O::ld(L.v[2]);
    const B wx = O::ld(L.w[0]), wy = O::ld(L.w[1]), wz = O::ld(L.w[2]);
    B prev = zero, now = zero;
    if constexpr (kFriction) {
      prev = O::ld(L.eval);
      now = prev + B(1.0);
      O::st(L.eval, O::select(e, now, prev));
    }
    for_each_overlap<O>(L, P, e, 0, P.range_in_contact_search,
                        [&](int i, int k, const B& s, const M& m, const B& ex, const B& ey,
                            const B& ez, const B& d, const B& inv_d, const B& reach) {
                          const B nx = ex * inv_d, ny = ey * inv_d, nz = ez * inv_d;
                          const B alpha = reach - d;
                          B fx, fy, fz, qx, qy, qz;
                          B scale = B(1.0);
                          if constexpr (!kFriction) {
                            // Constituent velocity v + omega x (s u); the force acts at the
                            // constituent centre.
                            qx = s * ux;
                            qy = s * uy;
                            qz = s * uz;
                            const B vkx = vx + (wy * qz - wz * qy);
                            const B vky = vy + (wz * qx - wx * qz);
                            const B vkz = vz + (wx * qy - wy * qx);
                            const B alpha_dot = -(vkx * nx + vky * ny + vkz * nz);
                            const B f = Law::template normal<O>(P, alpha, alpha_dot, reach, scale);
                            fx = f * nx;
                            fy = f * ny;
                            fz = f * nz;
                          } else {
                            // Contact point: the middle of the overlap, r_S - alpha/2 from the
                            // constituent centre along -n (MercuryDPM's convention); q is its lever
                            // arm.
                            const B b = B(P.radius) - B(0.5) * alpha;
                            qx = s * ux - b * nx;
                            qy = s * uy - b * ny;
                            qz = s * uz - b * nz;
                            const B vcx = vx + (wy * qz - wz * qy);
                            const B vcy = vy + (wz * qx - wx * qz);
                            const B vcz = vz + (wx * qy - wy * qx);
                            const B vn = vcx * nx + vcy * ny + vcz * nz;
                            // omega x n has no normal part: alpha_dot as without friction.
                            const B fn = Law::template normal<O>(P, alpha, -vn, reach, scale);
                            const B vtx = vcx - vn * nx, vty = vcy - vn * ny, vtz = vcz - vn * nz;
                            const std::size_t h =
                                (static_cast<std::size_t>(i) * P.n + k) * kMaxLanes;
                            B ftx, fty, ftz;
                            M slide;
                            tangential(L, P, m, h, nx, ny, nz, vtx, vty, vtz, fn, scale, prev, now,
                                       initial, ftx, fty, ftz, slide);
                            fx = fn * nx + ftx;
                            fy = fn * ny + fty;
                            fz = fn * nz + ftz;
                            Ftx = O::select(m, Ftx + ftx, Ftx);
                            Fty = O::select(m, Fty + fty, Fty);
                            Ftz = O::select(m, Ftz + ftz, Ftz);
                            sliding = O::select(slide, sliding + B(1.0), sliding);
                          }
                          Fx = O::select(m, Fx + fx, Fx);
                          Fy = O::select(m, Fy + fy, Fy);
                          Fz = O::select(m, Fz + fz, Fz);
                          Tx = O::select(m, Tx + (qy * fz - qz * fy), Tx);
                          Ty = O::select(m, Ty + (qz * fx - qx * fz), Ty);
                          Tz = O::select(m, Tz + (qx * fy - qy * fx), Tz);
                          cnt = O::select(m, cnt + B(1.0), cnt);
                          max_alpha = O::select(m & (max_alpha < alpha), alpha, max_alpha);
                        });
    // In a step a lane outside e is in free flight or empty: its last evaluation had no
    // contact, so its F, T, contacts and max_alpha are +0, as the sums left untouched by the
    // masks here. At a rod's start the other lanes are mid-run: they keep theirs.
    auto put = [&](double* p, const B& x) { O::st(p, initial ? O::select(e, x, O::ld(p)) : x); };
    put(L.F[0], Fx);
    put(L.F[1], Fy);
    put(L.F[2], Fz);
    put(L.T[0], Tx);
    put(L.T[1], Ty);
    put(L.T[2], Tz);
    put(L.contacts, cnt);
    put(L.max_alpha, max_alpha);
    if constexpr (kFriction) {
      put(L.Ft[0], Ftx);
      put(L.Ft[1], Fty);
      put(L.Ft[2], Ftz);
      put(L.sliding, sliding);
    }
    const M contact = e & (cnt > zero);
    const M free = e & !(cnt > zero);
    if (!initial) {
      // Evaluations in a row with a contact (RodBlock::sink_resting reads it).
      const B run_now = O::ld(L.contact_run);
      const B run_next = run_now + B(1.0);
      O::st(L.contact_run, O::select(contact, run_next, O::select(e, zero, run_now)));
      if (P.sink_at_run > 0 && O::any(contact & (run_next == B(P.sink_at_run)))) L.sink_due = 1;
    }
    if (P.skip_free_flight) {
      // A plan of 0 steps (a sphere within reach of the next step) is usually followed by more:
      // the next kPlanBackoff evaluations without contact do not plan (free_steps stays 0,
      // always exact; only the work changes). A contact resets it: a rod leaving one flies.
      O::st(L.plan_wait, O::select(contact, zero, O::ld(L.plan_wait)));
      for (unsigned bits = O::lane_bits(free); bits; bits &= bits - 1) {
        const int l = __builtin_ctz(bits);
        if (L.plan_wait[l] > 0) {
          L.plan_wait[l] -= 1;
          L.free_steps[l] = 0;
          continue;
        }
        const double f = plan_free_flight(L, P, l);
        L.free_steps[l] = f;
        if (f == 0) L.plan_wait[l] = kPlanBackoff;
      }
    }
    if (initial) return;
    if (O::any(contact)) {
      kick_linear(L, P, contact);
      Body::kick_second(L, P, contact);
    }
    const M runaway = e & !(max_alpha <= B(P.max_overlap));
    L.failed |= O::lane_bits(runaway);
  }

  // j steps in which every lane is in free flight, the state in registers.
  static void free_stretch(RodLanes& L, const LaneParams& P, std::int64_t it0, std::int64_t j,
                           bool plain) {
    const B zero(0.0), dt(P.dt), hg(P.half_g_dt);
    B rx = O::ld(L.r[0]), ry = O::ld(L.r[1]), rz = O::ld(L.r[2]);
    B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    const B vx = O::ld(L.v[0]), vy = O::ld(L.v[1]);
    B vz = O::ld(L.v[2]);
    B wx = O::ld(L.w[0]), wy = O::ld(L.w[1]), wz = O::ld(L.w[2]);
    const typename Body::Turn turn = Body::turn_of(L, P);
    const M act = O::ld(L.active) != zero;
    B bin = O::ld(L.bin_sum);
    M outside = act & (O::ld(L.entered) == zero);
    const bool all_active = O::all(act);
    bool any_outside = O::any(outside);
    for (std::int64_t i = 0; i < j; ++i) {
      vz = vz - hg;
      rx = rx + dt * vx;
      ry = ry + dt * vy;
      rz = rz + dt * vz;
      Body::rotate(turn, ux, uy, uz, wx, wy, wz);
      vz = vz - hg;
      if (!plain) continue;
      bin = all_active ? bin + O::abs(vz) : O::select(act, bin + O::abs(vz), bin);
      if (!any_outside) continue;
      const M entry = outside & (rz < zero);
      if (O::any(entry)) {
        record_entry(L, entry, it0 + i);
        outside = outside & !entry;
        any_outside = O::any(outside);
      }
    }
    st3(L.r, rx, ry, rz);
    st3(L.u, ux, uy, uz);
    if constexpr (Body::kOmegaChanges) st3(L.w, wx, wy, wz);
    O::st(L.v[2], vz);
    O::st(L.bin_sum, bin);
    O::st(L.free_steps, O::ld(L.free_steps) - B(static_cast<double>(j)));
  }

  // The body's free rotation of one step on the state in RodLanes.
  static void rotate(RodLanes& L, const LaneParams& P) {
    const typename Body::Turn turn = Body::turn_of(L, P);
    if (!turn.any) return;
    B ux = O::ld(L.u[0]), uy = O::ld(L.u[1]), uz = O::ld(L.u[2]);
    B wx = O::ld(L.w[0]), wy = O::ld(L.w[1]), wz = O::ld(L.w[2]);
    Body::rotate(turn, ux, uy, uz, wx, wy, wz);
    st3(L.u, ux, uy, uz);
    if constexpr (Body::kOmegaChanges) st3(L.w, wx, wy, wz);
  }

  static std::int64_t run(RodLanes& L, const LaneParams& P, std::int64_t k, bool plain) {
    const B zero(0.0), one(1.0), dt(P.dt), hg(P.half_g_dt);
    L.failed = 0;
    L.sink_due = 0;
    for (std::int64_t it = 1; it <= k; ++it) {
      // Every lane in free flight for the next j steps: the tight loop.
      const B fs_all = O::ld(L.free_steps);
      if (O::all(fs_all >= one)) {
        alignas(64) double fsl[kMaxLanes];
        O::st(fsl, fs_all);
        double j = static_cast<double>(k - it + 1);
        for (int l = 0; l < W; ++l) j = fsl[l] < j ? fsl[l] : j;  // empty lanes: never free
        const auto n = static_cast<std::int64_t>(j);
        free_stretch(L, P, it, n, plain);
        it += n - 1;
        continue;
      }
      // The first half kick, only where the last evaluation had contacts (elsewhere F = T = 0
      // and the body's cached rotation still holds).
      const M kicked = O::ld(L.contacts) > zero;
      if (O::any(kicked)) {
        kick_linear(L, P, kicked);
        Body::kick_first(L, P, kicked);
      }
      // Drift and free rotation.
      O::st(L.v[2], O::ld(L.v[2]) - hg);
      for (int c = 0; c < 3; ++c) O::st(L.r[c], O::ld(L.r[c]) + dt * O::ld(L.v[c]));
      rotate(L, P);
      // A lane in free flight skips the evaluation (no contact can begin), the others evaluate.
      const B fs = O::ld(L.free_steps);
      const M eval = (O::ld(L.active) != zero) & (fs == zero);
      O::st(L.free_steps, O::select(fs > zero, fs - one, fs));
      if (O::any(eval)) {
        rebuild_if_needed(L, P, eval);
        evaluate(L, P, eval, false);
      }
      const B vz = O::ld(L.v[2]) - hg;
      O::st(L.v[2], vz);
      if (L.failed) return it;
      if (!plain) continue;
      // The bookkeeping of a step without event: TrapDetector::feed_vz within a bin, entry.
      const M act = O::ld(L.active) != zero;
      O::st(L.bin_sum, O::select(act, O::ld(L.bin_sum) + O::abs(vz), O::ld(L.bin_sum)));
      const M entry = act & (O::ld(L.entered) == zero) & (O::ld(L.r[2]) < zero);
      record_entry(L, entry, it);
      if (L.sink_due) return it;  // this step done, bookkeeping included
    }
    return k;
  }

  static M lane_mask(int lane) {
    alignas(64) double m[kMaxLanes] = {};
    m[lane] = 1.0;
    return O::ld(m) != B(0.0);
  }

  static void start(RodLanes& L, const LaneParams& P, int lane) {
    const M m = lane_mask(lane);
    evaluate(L, P, m, true);
    Body::prepare(L, P, m);
  }
};

// The step table of one lane type: every (normal law, friction) pair, in LawKind's order.
template <class O>
LaneKernel lane_kernel_of(const char* isa) {
  LaneKernel k;
  k.width = O::W;
  k.isa = isa;
  k.step[0] = &RodStep<O, HookeLaw, false>::run;
  k.step[1] = &RodStep<O, HookeLaw, true>::run;
  k.step[2] = &RodStep<O, HertzLaw, false>::run;
  k.step[3] = &RodStep<O, HertzLaw, true>::run;
  k.start[0] = &RodStep<O, HookeLaw, false>::start;
  k.start[1] = &RodStep<O, HookeLaw, true>::start;
  k.start[2] = &RodStep<O, HertzLaw, false>::start;
  k.start[3] = &RodStep<O, HertzLaw, true>::start;
  return k;
}

}  // namespace
}  // namespace rodperc
