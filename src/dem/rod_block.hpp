#pragma once
// Rods in blocks. Rods never interact, so a block of them, one per lane of a vector register
// (or one, at width 1: the scalar path), takes its steps together: the one rod step
// (src/dem/rod_step.hpp) runs for every lane at once, with masks; a lane whose rod is in free
// flight just rides along. Lanes are refilled as rods freeze or end. The per-rod bookkeeping
// stays per rod (RodRun), reading a RodView; between events (sample, arrest tick, trap-window
// bin end) the step runs without leaving the kernel.
//
// A step in which one lane touches costs a force evaluation for the whole register, and the
// lanes beside it take a full step instead of a free-flight stretch. So the block holds
// kRodsInFlight rods in groups of lanes, each group its own register, and a rod that has been in
// contact for kRestingEvaluations evaluations in a row (a collision, resting, rattling or sliding
// on spheres) changes places with a rod not in contact of the lowest group that has one
// (RodBlock::sink_resting): rods in contact gather in the first groups, the others fly in the
// cheap stretches. The groups advance independently (rods share nothing); a lane's arithmetic
// never depends on its place, and a rod carries all its state (friction springs included) when
// it moves. Results: bitwise the same rod by rod at every width, whatever rods share a register.
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "dem/bed_image_grid.hpp"
#include "dem/dynamics.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_lanes.hpp"
#include "dem/rod_run.hpp"
#include "dem/rod_view.hpp"

namespace rodperc {

// The widest kernel this CPU runs (AVX-512, AVX2, else SSE2, the x86-64 baseline). The
// environment variable RODPERC_SIMD_ISA = sse2 | avx2 | avx512 caps it (tests compare them).
LaneKernel best_lane_kernel();

// The step of a task: its normal law and whether it has friction.
LawKind law_kind(const DynamicsParams& dyn);

// groups() groups of width() lanes. A rod's candidate list, view and bookkeeping are found
// through its holder index (0 .. holders() - 1), which stays with the rod when it changes lanes.
class RodBlock {
 public:
  // Rods integrated at once: 8 groups of 4 (AVX2), 4 of 8 (AVX-512), 16 of 2 (SSE2), 16 of 1
  // (scalar). Each rod in flight buffers its arrest ticks and samples (about 1 MB at 200 T).
  static constexpr int kRodsInFlight = 32;
  static constexpr int kMaxGroups = kRodsInFlight / 2;

  // groups = 0: kRodsInFlight / width (at most kMaxGroups).
  RodBlock(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& dyn,
           LaneKernel kernel, int groups = 0);

  int width() const { return kernel_.width; }
  int groups() const { return n_groups_; }
  int holders() const { return n_groups_ * kernel_.width; }
  int holder(int g, int lane) const { return holder_[g][lane]; }
  RodLanes& lanes(int g) { return *groups_[g].lanes; }
  const LaneParams& params() const { return params_; }

  // Lane l of group g takes a rod in state s: its candidates, a fresh spring history and its
  // forces at s / becomes empty.
  void start(int g, int lane, const RodState& s);
  void clear(int g, int lane);
  // The view of lane l's rod, with the lane's current state.
  const RodView& sync(int g, int lane);
  // Up to k steps of every lane of group g (LaneStepFn), the steps done; lanes(g).failed on a
  // runaway overlap. sink: stop once a lane has been in contact kRestingEvaluations times in a
  // row (then sink_resting(g)).
  std::int64_t step(int g, std::int64_t k, bool plain, bool sink) {
    groups_[g].params.sink_at_run = sink ? kRestingEvaluations : 0.0;
    return step_(*groups_[g].lanes, groups_[g].params, k, plain);
  }
  // A group below g has a lane not in contact kRestingEvaluations times in a row, or empty.
  bool room_below(int g) const;
  // Each rod of group g in contact for kRestingEvaluations evaluations in a row changes places
  // with the rod of a lower group that has been in contact least (or an empty lane), in the
  // lowest group that has one not in contact as long. Between the groups' kernel calls only.
  static constexpr double kRestingEvaluations = 4;
  void sink_resting(int g);

 private:
  struct Group {
    std::unique_ptr<RodLanes> lanes;
    LaneParams params;             // the task's constants, with this group's rebuild context
    std::vector<double> slot_buf;  // the lanes' candidates and springs, 64-byte aligned
    int capacity = 0;              // slots allocated
    RodBlock* block = nullptr;
    int g = 0;
  };
  // A spring carried across a rebuild: matched by bed sphere, image position and constituent.
  struct SavedSpring {
    std::int32_t sphere;
    int k;
    double x, y, z, xi[3];
  };
  static void rebuild(void* ctx, int lane);
  // Every per-lane field to the empty lane's value (candidates and springs apart).
  void reset_lane(int g, int lane);
  // The lane's candidates at its r, u (keep_springs: the springs of the pairs in contact move to
  // their new slots), and the holder's list into the lane's slots with fresh springs.
  void gather(int g, int lane, bool keep_springs);
  void write_slots(int g, int lane);
  void reserve_slots(int g, int slots);
  void update_slots(int g);
  void swap_lanes(int ga, int la, int gb, int lb);

  const BedImageGrid& grid_;
  LaneKernel kernel_;
  LaneStepFn step_ = nullptr;
  LaneStartFn start_ = nullptr;
  bool friction_ = false;
  double d_S_ = 0;
  LaneParams params_;
  int n_groups_ = 1;
  std::array<Group, kMaxGroups> groups_;
  std::array<std::array<int, kMaxLanes>, kMaxGroups> holder_{};
  std::vector<CandidateList> cand_;  // per holder
  std::vector<RodView> views_;       // per holder
  std::vector<SavedSpring> saved_;
};

// Runs the rods of task.res->rods (rod task.rod_begin + i) in blocks of `kernel`, committed in
// rod order. exact_failures: one group, rods in order, and a numerical failure reported as the
// task's (status "failed", the reason, the rods up to the failing one); otherwise returns false
// on a numerical failure of any rod, and the caller reruns the task with exact_failures (the
// scalar kernel), which reports the first failing rod of the range exactly.
bool run_rods_block(const BedImageGrid& grid, const DynamicsParams& dyn, const RodRunTask& task,
                    const std::function<RodState(std::int64_t)>& start, const RodProgress& progress,
                    LaneKernel kernel, bool exact_failures);

}  // namespace rodperc
