#pragma once
// The SIMD step of a block of rods (RodLanes), written once for any xsimd architecture and
// compiled once per instruction set by rod_block_<isa>.cpp (-ffp-contract=off: no fused
// multiply-add, so every lane rounds exactly as RodIntegrator does). Each section names the
// RodIntegrator function it mirrors; lanes that would not execute a branch there keep their
// values through select(), so a lane's bits never depend on the lanes beside it. Everything here
// has internal linkage (anonymous namespace): each translation unit keeps its own copy, built
// for its own instruction set.
#include <cmath>
#include <cstdint>
#include <xsimd/xsimd.hpp>

#include "dem/rod_lanes.hpp"

namespace rodperc {
namespace {

template <class Arch>
struct LaneStep {
  using B = xsimd::batch<double, Arch>;
  using M = xsimd::batch_bool<double, Arch>;
  static constexpr int W = static_cast<int>(B::size);
  static_assert(W <= kMaxLanes);

  // Bit l set: lane l of m (movemask, or the AVX-512 mask register itself).
  static unsigned lane_bits(const M& m) {
    if constexpr (W == 8)
      return static_cast<unsigned>(m.data);
    else if constexpr (W == 4)
      return static_cast<unsigned>(_mm256_movemask_pd(m.data));
    else
      return static_cast<unsigned>(_mm_movemask_pd(m.data));
  }
  template <class F>
  static void for_each_lane(unsigned bits, F&& f) {
    for (; bits; bits &= bits - 1) f(__builtin_ctz(bits));
  }

  // !(a >= b), true where either is NaN, as the scalar `if (a >= b) continue` lets NaN through:
  // one unordered compare (xsimd's operator! on masks costs several instructions).
  // (_CMP_NGE_UQ, which the SSE2 build's headers do not define.)
  static constexpr int kCmpNotGreaterEqualUnordered = 0x19;
  static M not_ge(const B& a, const B& b) {
    if constexpr (W == 8)
      return M(_mm512_cmp_pd_mask(a, b, kCmpNotGreaterEqualUnordered));
    else if constexpr (W == 4)
      return M(_mm256_cmp_pd(a, b, kCmpNotGreaterEqualUnordered));
    else
      return M(_mm_cmpnge_pd(a, b));
  }

  // The smallest lane of lo and the largest of hi (constituent_range: the masked-out lanes hold
  // +-1e300; a NaN lane drops out, as the scalar min/max would drop it).
  static void lane_min_max(const B& lo, const B& hi, double& a, double& b) {
    if constexpr (W == 8) {
      a = _mm512_reduce_min_pd(lo);
      b = _mm512_reduce_max_pd(hi);
    } else if constexpr (W == 4) {
      const __m128d m = _mm_min_pd(_mm256_castpd256_pd128(lo), _mm256_extractf128_pd(lo, 1));
      const __m128d x = _mm_max_pd(_mm256_castpd256_pd128(hi), _mm256_extractf128_pd(hi, 1));
      a = _mm_cvtsd_f64(_mm_min_sd(m, _mm_unpackhi_pd(m, m)));
      b = _mm_cvtsd_f64(_mm_max_sd(x, _mm_unpackhi_pd(x, x)));
    } else {
      a = _mm_cvtsd_f64(_mm_min_sd(lo, _mm_unpackhi_pd(lo, lo)));
      b = _mm_cvtsd_f64(_mm_max_sd(hi, _mm_unpackhi_pd(hi, hi)));
    }
  }

  static B ld(const double* p) { return B::load_aligned(p); }
  static void st(double* p, const B& x) { x.store_aligned(p); }
  static void st3(double (&p)[3][kMaxLanes], const B& x, const B& y, const B& z) {
    st(p[0], x);
    st(p[1], y);
    st(p[2], z);
  }

  // RodIntegrator::rotation_coefficients for the lanes of m (w2 > 0 there).
  static void rotation_coefficients(RodLanes& L, const LaneParams& P, const M& m) {
    const B dt(P.dt);
    const B w2 = ld(L.rot_w2);
    const B a2 = w2 * dt * dt;
    const B one(1.0);
    const B c = one - a2 * (B(0.5) - a2 * (B(1.0 / 24.0) - a2 * B(1.0 / 720.0)));
    const B s = dt * (one - a2 * (B(1.0 / 6.0) - a2 * (B(1.0 / 120.0) - a2 * B(1.0 / 5040.0))));
    st(L.rot_c, xsimd::select(m, c, ld(L.rot_c)));
    st(L.rot_s, xsimd::select(m, s, ld(L.rot_s)));
    const M big = m & !(a2 < B(1e-4));
    for_each_lane(lane_bits(big), [&](int l) {
      const double wn = std::sqrt(L.rot_w2[l]);
      L.rot_c[l] = std::cos(wn * P.dt);
      L.rot_s[l] = std::sin(wn * P.dt) / wn;
    });
  }

  // v += hm F, w += hi T on the lanes of m, then omega's rotation coefficients (full_step).
  static void kick(RodLanes& L, const LaneParams& P, const M& m) {
    const B hm(P.hm), hi(P.hi);
    for (int c = 0; c < 3; ++c) {
      st(L.v[c], xsimd::select(m, ld(L.v[c]) + hm * ld(L.F[c]), ld(L.v[c])));
      st(L.w[c], xsimd::select(m, ld(L.w[c]) + hi * ld(L.T[c]), ld(L.w[c])));
    }
  }

  static void update_rotation(RodLanes& L, const LaneParams& P, const M& m) {
    const B wx = ld(L.w[0]), wy = ld(L.w[1]), wz = ld(L.w[2]);
    const B w2 = xsimd::select(m, wx * wx + wy * wy + wz * wz, ld(L.rot_w2));
    st(L.rot_w2, w2);
    rotation_coefficients(L, P, m & (w2 > B(0.0)));
  }

  // RodIntegrator::rotate_axis: u turned about omega (cos rc, sin/|omega| rs), renormalised.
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

  // RodIntegrator::rotate_axis on the lanes with rot_w2 > 0.
  static void rotate_axis(RodLanes& L) {
    const M m = ld(L.rot_w2) > B(0.0);
    if (!xsimd::any(m)) return;
    const B ux = ld(L.u[0]), uy = ld(L.u[1]), uz = ld(L.u[2]);
    B nx, ny, nz;
    turned(ux, uy, uz, ld(L.w[0]), ld(L.w[1]), ld(L.w[2]), ld(L.rot_c), ld(L.rot_s), nx, ny, nz);
    st(L.u[0], xsimd::select(m, nx, ux));
    st(L.u[1], xsimd::select(m, ny, uy));
    st(L.u[2], xsimd::select(m, nz, uz));
  }

  // The lanes of `entry` went below z = 0 at iteration `it` of a plain run.
  static void record_entry(RodLanes& L, const M& entry, std::int64_t it) {
    for_each_lane(lane_bits(entry), [&](int l) {
      L.entered[l] = 1.0;
      L.entry_iter[l] = it;
    });
  }

  // RodIntegrator::rebuild_if_needed for the lanes of e.
  static void rebuild_if_needed(RodLanes& L, const LaneParams& P, const M& e) {
    const B dr0 = ld(L.r[0]) - ld(L.r0[0]), dr1 = ld(L.r[1]) - ld(L.r0[1]),
            dr2 = ld(L.r[2]) - ld(L.r0[2]);
    const B du0 = ld(L.u[0]) - ld(L.u0[0]), du1 = ld(L.u[1]) - ld(L.u0[1]),
            du2 = ld(L.u[2]) - ld(L.u0[2]);
    const double half = 0.5 * P.skin;
    const B lim2(half * half);
    const B h(P.half_axis);
    const M need = e & ((dr0 * dr0 + dr1 * dr1 + dr2 * dr2 > lim2) |
                        (h * h * (du0 * du0 + du1 * du1 + du2 * du2) > lim2));
    for_each_lane(lane_bits(need), [&](int l) { P.rebuild(P.ctx, l); });
  }

  // Time [T] until a gap (>= 0, margin included) can close when it shrinks at most at `speed`
  // and gravity adds g t^2 / 2: RodIntegrator::plan_free_flight's tau.
  static double tau_isotropic(double gap, double speed, double g) {
    if (g > 0) return 2.0 * gap / (speed + std::sqrt(speed * speed + 2.0 * g * gap));
    return speed > 0 ? gap / speed : 1e6;
  }

  // Free flight of lane l (no contact at this evaluation): how many steps no contact can begin.
  // RodIntegrator::plan_free_flight bounds every candidate by the nearest one's clearance and
  // the largest speed of any constituent, |v| + h |omega|. Here each candidate that could bind
  // also gets a directional bound, per constituent k: |x_k(t) - X| >= d_k + (x_k(t) -
  // x_k(0)).n_k (Cauchy-Schwarz, n_k the unit vector from X to x_k), and x_k moves by v t - g
  // t^2/2 z (the half-step lag: g dt) and at most |s_k| |omega| t by the rotation, so
  //   |x_k(t) - X| - reach >= gap_k + (v.n_k - |s_k| |omega| - g dt) t - g t^2 / 2.
  // The larger of the two bounds holds. A rod leaving a contact moves away from that sphere:
  // the isotropic bound would replan every few steps, this one lets it fly. Only the number of
  // skipped contact searches changes: every step is bitwise the step the scalar path takes
  // (free steps are full steps without contacts; the candidate list is exact either way and its
  // order does not depend on where it was built). Scalar, lane by lane: usually one lane plans,
  // and a vector of square roots and divisions for one lane costs more than the scalar ones.
  static double plan_free_flight(const RodLanes& L, const LaneParams& P, int l) {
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
    const double q = tau / P.dt;
    const std::int64_t steps = static_cast<std::int64_t>(1e6 < q ? 1e6 : q) - 1;  // as there
    return steps > 0 ? static_cast<double>(steps) : 0.0;
  }

  // The constituents that can touch the sphere of a slot, for the lanes of m: d^2 = perp^2 +
  // (s_k - t0)^2 with perp^2 = |X - r|^2 - t0^2, so only |s_k - t0| < w = sqrt(reach^2 -
  // perp^2) can. The margin kRangeMargin_d_L covers the round-off between this formula and
  // compute_forces' d^2 (a few ulp of |X - r|^2 <= 2 d_L^2, so w is off by at most ~1e-7 d_L
  // when reach^2 - perp^2 is near 0) and s_k's deviation from s_0 + k pitch (< 1e-9 pitch, as
  // RodBlock checks). Skipping changes nothing but the work: the constituents kept are tested
  // exactly as compute_forces does. A lane gone NaN is caught by RodRun and its task rerun on
  // the scalar path; here NaN only must not reach a conversion to int (it gives the full range).
  static constexpr double kRangeMargin_d_L = 1e-6;
  static void constituent_range(const LaneParams& P, const M& m, const B& dd, const B& t0,
                                const B& reach2, int& k_lo, int& k_hi) {
    const B w = xsimd::sqrt(xsimd::max(reach2 - (dd - t0 * t0), B(0.0)));
    double a, b;
    lane_min_max(xsimd::select(m, t0 - w, B(1e300)), xsimd::select(m, t0 + w, B(-1e300)), a, b);
    constituents_within(P, a, b, k_lo, k_hi);
  }

  // The constituents k_lo..k_hi with s_k in [a, b] widened by kRangeMargin_d_L (uniform pitch).
  static void constituents_within(const LaneParams& P, double a, double b, int& k_lo, int& k_hi) {
    const double last = P.n - 1.0;
    a = (a - kRangeMargin_d_L - P.s_k[0]) * P.inv_pitch;
    b = (b + kRangeMargin_d_L - P.s_k[0]) * P.inv_pitch;
    k_lo = a > 0.0 ? (a < last ? static_cast<int>(std::ceil(a)) : P.n - 1) : 0;   // NaN: 0
    k_hi = b < last ? (b > 0.0 ? static_cast<int>(std::floor(b)) : 0) : P.n - 1;  // NaN: n-1
    if (a > last) k_lo = P.n;  // beyond the last constituent: none
    if (b < 0.0) k_hi = -1;    // before the first: none
  }

  // d = sqrt(d2), inv_d = 1 / d on the lanes of m. With 8 lanes a contact is usually one lane's,
  // and a 512-bit square root and division wait far longer than scalar ones (measured, n = 11):
  // then the lane's values are computed in scalar code and broadcast (the same IEEE results).
  static void root_and_inverse(const M& m, const B& d2, B& d, B& inv_d) {
    if constexpr (W == 8) {
      const unsigned bits = lane_bits(m);
      if ((bits & (bits - 1)) == 0) {
        alignas(64) double x[kMaxLanes];
        st(x, d2);
        const double dl = std::sqrt(x[__builtin_ctz(bits)]);
        d = B(dl);
        inv_d = B(1.0 / dl);
        return;
      }
    }
    d = xsimd::sqrt(d2);
    inv_d = B(1.0) / d;
  }

  // The slots the lanes of m use (the block's largest list is padding for the others).
  static int slots_of(const RodLanes& L, const M& m) {
    double most = 0;
    for_each_lane(lane_bits(m), [&](int l) { most = L.n_cand[l] > most ? L.n_cand[l] : most; });
    return static_cast<int>(most);
  }

  static constexpr double kPlanBackoff = 4;
  static void evaluate(RodLanes& L, const LaneParams& P, const M& e) {
    const B zero(0.0);
    B Fx = zero, Fy = zero, Fz = zero, Tx = zero, Ty = zero, Tz = zero;
    B cnt = zero, max_alpha = zero;
    const B rx = ld(L.r[0]), ry = ld(L.r[1]), rz = ld(L.r[2]);
    const B ux = ld(L.u[0]), uy = ld(L.u[1]), uz = ld(L.u[2]);
    const B vx = ld(L.v[0]), vy = ld(L.v[1]), vz = ld(L.v[2]);
    const B wx = ld(L.w[0]), wy = ld(L.w[1]), wz = ld(L.w[2]);
    const B h(P.half_axis), mh(-P.half_axis);
    const B k_n(P.k_n), gamma_n(P.gamma_n);
    const int slots = slots_of(L, e);
    for (int i = 0; i < slots; ++i) {
      const std::size_t o = static_cast<std::size_t>(i) * kMaxLanes;
      const B dx = ld(L.cx + o) - rx, dy = ld(L.cy + o) - ry, dz = ld(L.cz + o) - rz;
      const B reach2 = ld(L.reach2 + o);
      const B t0 = dx * ux + dy * uy + dz * uz;
      const B t = xsimd::select(t0 < mh, mh, xsimd::select(h < t0, h, t0));  // std::clamp
      const B px = dx - t * ux, py = dy - t * uy, pz = dz - t * uz;
      const B clear2 = px * px + py * py + pz * pz - reach2;
      const B reach = ld(L.reach + o);
      const M touch = e & not_ge(clear2, zero);  // compute_forces: `continue` when >= 0
      if (!xsimd::any(touch)) continue;
      int k_lo = 0, k_hi = P.n - 1;
      if (P.range_in_contact_search)
        constituent_range(P, touch, dx * dx + dy * dy + dz * dz, t0, reach2, k_lo, k_hi);
      for (int k = k_lo; k <= k_hi; ++k) {
        const B s(P.s_k[k]);
        const B ex = s * ux - dx, ey = s * uy - dy, ez = s * uz - dz;
        const B d2 = ex * ex + ey * ey + ez * ez;
        const M m = touch & not_ge(d2, reach2);
        if (!xsimd::any(m)) continue;
        B d, inv_d;
        root_and_inverse(m, d2, d, inv_d);
        const B nx = ex * inv_d, ny = ey * inv_d, nz = ez * inv_d;
        const B alpha = reach - d;
        const B ax = s * ux, ay = s * uy, az = s * uz;
        const B vkx = vx + (wy * az - wz * ay);
        const B vky = vy + (wz * ax - wx * az);
        const B vkz = vz + (wx * ay - wy * ax);
        const B alpha_dot = -(vkx * nx + vky * ny + vkz * nz);
        B f = k_n * alpha + gamma_n * alpha_dot;  // LinearSpringDashpot::force
        if (P.clip_attractive) f = xsimd::select(f < zero, zero, f);
        const B fx = f * nx, fy = f * ny, fz = f * nz;
        Fx = xsimd::select(m, Fx + fx, Fx);
        Fy = xsimd::select(m, Fy + fy, Fy);
        Fz = xsimd::select(m, Fz + fz, Fz);
        Tx = xsimd::select(m, Tx + (ay * fz - az * fy), Tx);
        Ty = xsimd::select(m, Ty + (az * fx - ax * fz), Ty);
        Tz = xsimd::select(m, Tz + (ax * fy - ay * fx), Tz);
        cnt = xsimd::select(m, cnt + B(1.0), cnt);
        max_alpha = xsimd::select(m & (max_alpha < alpha), alpha, max_alpha);
      }
    }
    // A lane outside e is in free flight or empty: its last evaluation had no contact, so its
    // F, T, contacts and max_alpha are +0, as the sums left untouched by the masks here.
    st3(L.F, Fx, Fy, Fz);
    st3(L.T, Tx, Ty, Tz);
    st(L.contacts, cnt);
    st(L.max_alpha, max_alpha);
    const M contact = e & (cnt > zero);
    const M free = e & !(cnt > zero);
    // Evaluations in a row with a contact (RodBlock::sink_resting reads it).
    const B run_now = ld(L.contact_run);
    const B run_next = run_now + B(1.0);
    st(L.contact_run, xsimd::select(contact, run_next, xsimd::select(e, zero, run_now)));
    if (P.sink_at_run > 0 && xsimd::any(contact & (run_next == B(P.sink_at_run)))) L.sink_due = 1;
    if (P.skip_free_flight) {
      // A plan of 0 steps (a sphere within reach of the next step) is usually followed by more:
      // the next kPlanBackoff evaluations without contact do not plan (free_steps stays 0,
      // always exact; only the work changes). A contact resets it: a rod leaving one flies.
      st(L.plan_wait, xsimd::select(contact, zero, ld(L.plan_wait)));
      for_each_lane(lane_bits(free), [&](int l) {
        if (L.plan_wait[l] > 0) {
          L.plan_wait[l] -= 1;
          L.free_steps[l] = 0;
          return;
        }
        const double f = plan_free_flight(L, P, l);
        L.free_steps[l] = f;
        if (f == 0) L.plan_wait[l] = kPlanBackoff;
      });
    }
    if (xsimd::any(contact)) {
      kick(L, P, contact);
      // Keep omega perpendicular to u (full_step).
      const B nwx = ld(L.w[0]), nwy = ld(L.w[1]), nwz = ld(L.w[2]);
      const B wu = nwx * ux + nwy * uy + nwz * uz;
      st(L.w[0], xsimd::select(contact, nwx - wu * ux, nwx));
      st(L.w[1], xsimd::select(contact, nwy - wu * uy, nwy));
      st(L.w[2], xsimd::select(contact, nwz - wu * uz, nwz));
      // full_step also caches omega's rotation coefficients here; nothing reads them: a lane
      // with contacts takes the first half kick of its next step, which computes them again.
    }
    // full_step's return value: max_alpha <= max_overlap.
    const M runaway = e & !(max_alpha <= B(P.max_overlap));
    L.failed |= lane_bits(runaway);
  }

  // j steps in which every lane is in free flight (free_step), the state in registers.
  static void free_stretch(RodLanes& L, const LaneParams& P, std::int64_t it0, std::int64_t j,
                           bool plain) {
    const B zero(0.0), dt(P.dt), hg(P.half_g_dt);
    B rx = ld(L.r[0]), ry = ld(L.r[1]), rz = ld(L.r[2]);
    B ux = ld(L.u[0]), uy = ld(L.u[1]), uz = ld(L.u[2]);
    const B vx = ld(L.v[0]), vy = ld(L.v[1]);
    B vz = ld(L.v[2]);
    const B wx = ld(L.w[0]), wy = ld(L.w[1]), wz = ld(L.w[2]);
    const B rc = ld(L.rot_c), rs = ld(L.rot_s);
    const M turning = ld(L.rot_w2) > zero;
    const bool any_turning = xsimd::any(turning), all_turning = xsimd::all(turning);
    const M act = ld(L.active) != zero;
    B bin = ld(L.bin_sum);
    M outside = act & (ld(L.entered) == zero);
    const bool all_active = xsimd::all(act);
    bool any_outside = xsimd::any(outside);
    for (std::int64_t i = 0; i < j; ++i) {
      vz = vz - hg;
      rx = rx + dt * vx;
      ry = ry + dt * vy;
      rz = rz + dt * vz;
      if (all_turning) {  // rotate_axis, every lane: no select
        B nx, ny, nz;
        turned(ux, uy, uz, wx, wy, wz, rc, rs, nx, ny, nz);
        ux = nx;
        uy = ny;
        uz = nz;
      } else if (any_turning) {
        B nx, ny, nz;
        turned(ux, uy, uz, wx, wy, wz, rc, rs, nx, ny, nz);
        ux = xsimd::select(turning, nx, ux);
        uy = xsimd::select(turning, ny, uy);
        uz = xsimd::select(turning, nz, uz);
      }
      vz = vz - hg;
      if (!plain) continue;
      bin = all_active ? bin + xsimd::abs(vz) : xsimd::select(act, bin + xsimd::abs(vz), bin);
      if (!any_outside) continue;
      const M entry = outside & (rz < zero);
      if (xsimd::any(entry)) {
        record_entry(L, entry, it0 + i);
        outside = outside & !entry;
        any_outside = xsimd::any(outside);
      }
    }
    st3(L.r, rx, ry, rz);
    st3(L.u, ux, uy, uz);
    st(L.v[2], vz);
    st(L.bin_sum, bin);
    st(L.free_steps, ld(L.free_steps) - B(static_cast<double>(j)));
  }

  static std::int64_t run(RodLanes& L, const LaneParams& P, std::int64_t k, bool plain) {
    const B zero(0.0), one(1.0), dt(P.dt), hg(P.half_g_dt);
    L.failed = 0;
    L.sink_due = 0;
    for (std::int64_t it = 1; it <= k; ++it) {
      // Every lane in free flight for the next j steps: the tight loop.
      const B fs_all = ld(L.free_steps);
      if (xsimd::all(fs_all >= one)) {
        alignas(64) double fsl[kMaxLanes];
        st(fsl, fs_all);
        double j = static_cast<double>(k - it + 1);
        for (int l = 0; l < W; ++l) j = fsl[l] < j ? fsl[l] : j;  // empty lanes: kNeverFree
        const auto n = static_cast<std::int64_t>(j);
        free_stretch(L, P, it, n, plain);
        it += n - 1;
        continue;
      }
      // full_step: the first half kick, only where the last evaluation had contacts.
      const M kicked = ld(L.contacts) > zero;
      if (xsimd::any(kicked)) {
        kick(L, P, kicked);
        update_rotation(L, P, kicked);
      }
      // Both steps: drift and rotation.
      st(L.v[2], ld(L.v[2]) - hg);
      for (int c = 0; c < 3; ++c) st(L.r[c], ld(L.r[c]) + dt * ld(L.v[c]));
      rotate_axis(L);
      // step(): a lane in free flight takes free_step, the others full_step's evaluation.
      const B fs = ld(L.free_steps);
      const M eval = (ld(L.active) != zero) & (fs == zero);
      st(L.free_steps, xsimd::select(fs > zero, fs - one, fs));
      if (xsimd::any(eval)) {
        rebuild_if_needed(L, P, eval);
        evaluate(L, P, eval);
      }
      const B vz = ld(L.v[2]) - hg;
      st(L.v[2], vz);
      if (L.failed) return it;
      if (!plain) continue;
      // The bookkeeping of a step without event: TrapDetector::feed_vz within a bin, entry.
      const M act = ld(L.active) != zero;
      st(L.bin_sum, xsimd::select(act, ld(L.bin_sum) + xsimd::abs(vz), ld(L.bin_sum)));
      const M entry = act & (ld(L.entered) == zero) & (ld(L.r[2]) < zero);
      record_entry(L, entry, it);
      if (L.sink_due) return it;  // this step done, bookkeeping included
    }
    return k;
  }
};

}  // namespace
}  // namespace rodperc

// The entry point of one instruction set: rod_block_<isa>.cpp is this line.
#define RODPERC_LANE_KERNEL(isa, arch)                                    \
  namespace rodperc {                                                     \
  LaneKernel lane_kernel_##isa() {                                        \
    return {LaneStep<xsimd::arch>::W, &LaneStep<xsimd::arch>::run, #isa}; \
  }                                                                       \
  }
