#pragma once
// The lane types the one rod step (src/dem/rod_step.hpp) is written for: a vector register of
// rods (xsimd, one rod per lane) or a single rod (width 1, plain double and bool). The step only
// uses the operations below and the arithmetic operators, so the scalar path is the width-1
// instantiation of the vector code and every lane rounds exactly as a lone rod does.
// Internal linkage throughout: each instruction set's translation unit keeps its own copy.
#include <cmath>

#include "dem/rod_lanes.hpp"

#if defined(RODPERC_LANES_XSIMD)
#include <xsimd/xsimd.hpp>
#endif

namespace rodperc {
namespace {

// One rod: the width-1 lane type.
struct ScalarLanes {
  using B = double;
  using M = bool;
  static constexpr int W = 1;
  static B ld(const double* p) { return *p; }
  static void st(double* p, B x) { *p = x; }
  static B select(M m, B a, B b) { return m ? a : b; }
  static bool any(M m) { return m; }
  static bool all(M m) { return m; }
  static unsigned lane_bits(M m) { return m ? 1u : 0u; }
  static B sqrt(B x) { return std::sqrt(x); }
  static B abs(B x) { return std::fabs(x); }
  static B max(B a, B b) { return a > b ? a : b; }  // NaN: b, as maxpd
  // !(a >= b): true where either is NaN, as `if (a >= b) continue` lets NaN through.
  static M not_ge(B a, B b) { return !(a >= b); }
  static void lane_min_max(B lo, B hi, double& a, double& b) {
    a = lo;
    b = hi;
  }
  static const char* isa() { return "scalar"; }
};

#if defined(RODPERC_LANES_XSIMD)
// A vector register of rods on instruction set Arch.
template <class Arch>
struct SimdLanes {
  using B = xsimd::batch<double, Arch>;
  using M = xsimd::batch_bool<double, Arch>;
  static constexpr int W = static_cast<int>(B::size);
  static_assert(W <= kMaxLanes);
  static B ld(const double* p) { return B::load_aligned(p); }
  static void st(double* p, const B& x) { x.store_aligned(p); }
  static B select(const M& m, const B& a, const B& b) { return xsimd::select(m, a, b); }
  static bool any(const M& m) { return xsimd::any(m); }
  static bool all(const M& m) { return xsimd::all(m); }
  static B sqrt(const B& x) { return xsimd::sqrt(x); }
  static B abs(const B& x) { return xsimd::abs(x); }
  static B max(const B& a, const B& b) { return xsimd::max(a, b); }

  // Bit l set: lane l of m (movemask, or the AVX-512 mask register itself).
  static unsigned lane_bits(const M& m) {
    if constexpr (W == 8)
      return static_cast<unsigned>(m.data);
    else if constexpr (W == 4)
      return static_cast<unsigned>(_mm256_movemask_pd(m.data));
    else
      return static_cast<unsigned>(_mm_movemask_pd(m.data));
  }

  // !(a >= b) in one unordered compare (xsimd's operator! on masks costs several instructions;
  // _CMP_NGE_UQ, which the SSE2 build's headers do not define).
  static constexpr int kCmpNotGreaterEqualUnordered = 0x19;
  static M not_ge(const B& a, const B& b) {
    if constexpr (W == 8)
      return M(_mm512_cmp_pd_mask(a, b, kCmpNotGreaterEqualUnordered));
    else if constexpr (W == 4)
      return M(_mm256_cmp_pd(a, b, kCmpNotGreaterEqualUnordered));
    else
      return M(_mm_cmpnge_pd(a, b));
  }

  // The smallest lane of lo and the largest of hi (a NaN lane drops out, as the scalar min/max
  // would drop it).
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
};
#endif

}  // namespace
}  // namespace rodperc
