#pragma once
// The plain structure-of-arrays state of a block of rods, one rod per lane of a vector register
// (width 1: one rod), that the one rod step (src/dem/rod_step.hpp) works on, and the step's entry
// points. Plain data only: this header is included by the step's translation units, which are
// compiled for specific instruction sets, so it must not bring inline code that the linker could
// pick for the baseline build (no std containers here).
//
// Every lane does exactly the operations a lone rod does, in the same order and without fused
// multiply-adds (the step's files are compiled with -ffp-contract=off): a rod's result is bitwise
// the same at every width and does not depend on the rods beside it.
#include <cstdint>

#include "geometry/rod_geometry.hpp"

namespace rodperc {

constexpr int kMaxLanes = 8;  // AVX-512: 8 doubles

// The body's cached rotation (what its free rotation over one step needs), per lane. The
// straight rod without friction (omega normal to u): |omega|^2 and the cos / sin(a)/|omega| of
// the angle a = |omega| dt. The symmetric top (friction): the angular momentum L, its direction
// e and size, omega . u, and the cos / sin of the precession angle |L| dt / I_perp.
enum RotationSlot : int {
  kRotW2 = 0,
  kRotC = 1,
  kRotS = 2,
  kTopL = 0,  // 0, 1, 2
  kTopE = 3,  // 3, 4, 5
  kTopLMag = 6,
  kTopWPar = 7,
  kTopC = 8,
  kTopS = 9,
  kRotationSlots = 10
};

// Lane l of every array is one rod. Lanes past the block's width, and empty lanes, never
// evaluate forces.
struct alignas(64) RodLanes {
  double r[3][kMaxLanes], u[3][kMaxLanes], v[3][kMaxLanes], w[3][kMaxLanes];
  double F[3][kMaxLanes], T[3][kMaxLanes];  // contact force and torque of the last evaluation
  double rot[kRotationSlots][kMaxLanes];    // RotationSlot
  double Ft[3][kMaxLanes];        // tangential contact force of the last evaluation (friction)
  double sliding[kMaxLanes];      // contacts at the Coulomb limit then (friction)
  double eval[kMaxLanes];         // force evaluations since the rod's start (friction history)
  double contacts[kMaxLanes];     // pairs in contact at the last evaluation (exact integers)
  double max_alpha[kMaxLanes];    // largest overlap then [d_L]
  double free_steps[kMaxLanes];   // steps left of provable free flight (exact integers)
  double plan_wait[kMaxLanes];    // evaluations without contact left before the next plan
  double contact_run[kMaxLanes];  // evaluations in a row with a contact (exact integers)
  double r0[3][kMaxLanes], u0[3][kMaxLanes];  // rod centre and axis at the candidate build
  double n_cand[kMaxLanes];                   // candidates of the lane (slots past it: padding)
  double active[kMaxLanes];                   // 1: the lane holds a rod
  double bin_sum[kMaxLanes];                  // TrapDetector::bin_sum of the lane's rod
  double entered[kMaxLanes];                  // 1: the centre has been below z = 0
  std::int64_t entry_iter[kMaxLanes];         // plain run: its step (1..k) of the entry, 0 if none
  std::uint32_t failed = 0;                   // lanes with a runaway overlap in the last step
  std::uint32_t sink_due = 0;  // a lane's contact_run reached LaneParams::sink_at_run
  // Candidates, slot-major: slot i of lane l at [i * kMaxLanes + l]; `slots` slots in use (the
  // largest list of the block), padding far away (never in reach, never the nearest).
  double *cx = nullptr, *cy = nullptr, *cz = nullptr, *reach = nullptr, *reach2 = nullptr;
  // Friction: the tangential spring of pair (slot i, constituent k) of lane l at
  // [(i * n + k) * kMaxLanes + l], and the evaluation it was last in contact at (-1: never).
  double *hx = nullptr, *hy = nullptr, *hz = nullptr, *hstamp = nullptr;
  int slots = 0;
};

// What every lane shares (one task): the body's and the contact law's constants.
struct LaneParams {
  double dt = 0, hm = 0, hi = 0, half_g_dt = 0, gravity_abs = 0;
  double half_dt = 0, I_perp = 0, inv_I_perp = 0, I_par = 0, inv_I_par = 0;
  double half_axis = 0, skin = 0, max_overlap = 0;
  double max_reach = 0;  // largest (d_S + d_j) / 2 of the bed
  double radius = 0;     // constituent radius d_S / 2
  // Normal law (contact_law.hpp): k_n, gamma_n; Hertz scales both by sqrt(alpha R_eff /
  // (alpha_ref R_ref)), hertz_c = radius / (alpha_ref R_ref) (R_eff = radius (reach - radius) /
  // reach).
  double k_n = 0, gamma_n = 0, hertz_c = 0;
  // Tangential law (friction): k_t, gamma_t, mu, 1 / k_t.
  double k_t = 0, gamma_t = 0, mu = 0, inv_k_t = 0;
  bool clip_attractive = false, skip_free_flight = true;
  // > 0: the step in which a lane's contact_run reaches it ends the kernel call (RodBlock moves
  // that rod to a register of rods in contact); 0: never.
  double sink_at_run = 0;
  int n = 0;
  double s_k[kMaxConstituents] = {};
  // Spacing of the constituents when uniform and long enough for skipping the ones out of reach
  // of a candidate to pay (rod_step.hpp: constituents_within); 0: test them all. The
  // free-flight plans skip them whenever pitch > 0; the contact search only when also
  // range_in_contact_search (measured per vector width: RodBlock).
  double pitch = 0, inv_pitch = 0;
  bool range_in_contact_search = false;
  // Rebuilds lane l's candidate list at its current r, u (RodLanes may be reallocated), carrying
  // the springs of the pairs in contact with friction.
  void (*rebuild)(void* ctx, int lane) = nullptr;
  void* ctx = nullptr;
};

// k steps of every active lane. plain: also the bookkeeping of a step with no event (adds
// |v_z| to bin_sum, records the entry below z = 0); otherwise the caller does the bookkeeping.
// Returns the steps done: fewer than k when a lane had a runaway overlap (RodLanes::failed) or
// a lane has been in contact for LaneParams::sink_at_run evaluations (RodLanes::sink_due).
using LaneStepFn = std::int64_t (*)(RodLanes& lanes, const LaneParams& p, std::int64_t k,
                                    bool plain);
// A rod just placed in lane l (state, candidates and a fresh history in place): its forces at
// that state, without kicks or spring increments, its free-flight plan and its body's rotation.
using LaneStartFn = void (*)(RodLanes& lanes, const LaneParams& p, int lane);

// The normal law and the tangential law of a task: one step per pair (and per width).
enum class LawKind : std::uint8_t {
  HookeFrictionless,
  HookeFriction,
  HertzFrictionless,
  HertzFriction
};
constexpr int kLawKinds = 4;

struct LaneKernel {
  int width = 0;  // lanes (doubles per register); 0: none
  LaneStepFn step[kLawKinds] = {};
  LaneStartFn start[kLawKinds] = {};
  const char* isa = "";
};

// The steps compiled into this build, one file per instruction set (rod_step_<isa>.cpp).
LaneKernel lane_kernel_scalar();
LaneKernel lane_kernel_sse2();
LaneKernel lane_kernel_avx2();
LaneKernel lane_kernel_avx512();

}  // namespace rodperc
