#pragma once
// SIMD across rods. Rods never interact, so a block of them, one per lane of a
// vector register, takes its steps together: the rigid-body update and the capsule filter of
// the candidate slots run for every lane at once, with masks (src/dem/rod_block_kernel.hpp);
// a lane whose rod is in free flight just rides along. Lanes are refilled as rods freeze or end.
// The per-rod bookkeeping stays per lane (RodRun), on a RodIntegrator per rod that holds its
// candidate list and, when the bookkeeping needs it, its state: between events (sample, arrest
// tick, trap-window bin end) the kernel runs the steps without leaving it.
//
// A step in which one lane touches costs a force evaluation for the whole register, and the
// lanes beside it take a full step instead of a free-flight stretch. So the block holds
// kRodsInFlight rods in groups of lanes, each group its own register, and a rod that has been in
// contact for kRestingEvaluations evaluations in a row (a collision, resting, rattling or sliding
// on spheres) changes places with a rod not in contact of the lowest group that has one
// (RodBlock::sink_resting): rods in contact gather in the first groups, the others fly in the
// cheap stretches. The groups advance independently (rods share nothing); a lane's arithmetic
// never depends on its place, and a rod carries all its state when it moves.
// Results: bitwise those of the scalar path, rod by rod, whatever rods share a register.
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "dem/bed_image_grid.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_integrator.hpp"
#include "dem/rod_lanes.hpp"
#include "dem/rod_run.hpp"

namespace rodperc {

// The widest kernel this CPU runs (AVX-512, AVX2, else SSE2, the x86-64 baseline). The
// environment variable RODPERC_SIMD_ISA = sse2 | avx2 | avx512 caps it (tests compare them).
LaneKernel best_lane_kernel();

// groups() groups of width() lanes and, per rod held, the RodIntegrator that owns its candidate
// list. A rod's RodIntegrator and bookkeeping are found through its holder index (0 ..
// holders() - 1), which stays with the rod when it changes lanes.
class RodBlock {
 public:
  // Rods integrated at once: 8 groups of 4 (AVX2), 4 of 8 (AVX-512), 16 of 2 (SSE2). Measured
  // at n = 11 (AVX2, bench/RESULTS.md): 16 rods 16.1, 32 rods 15.35, 64 rods 15.24 ns per
  // rod-step, against 16.1 with 32 rods sorted only at events and 17.9 with one group of 4.
  // Each rod in flight buffers its arrest ticks and samples (about 1 MB at 200 T): 32, not 64.
  static constexpr int kRodsInFlight = 32;
  static constexpr int kMaxGroups = kRodsInFlight / 2;

  RodBlock(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& dyn,
           LaneKernel kernel);

  int width() const { return kernel_.width; }
  int groups() const { return n_groups_; }
  int holders() const { return n_groups_ * kernel_.width; }
  // The holder of lane l of group g, and its integrator.
  int holder(int g, int lane) const { return holder_[g][lane]; }
  RodIntegrator& integrator(int g, int lane) { return integ_[holder_[g][lane]]; }
  RodLanes& lanes(int g) { return *groups_[g].lanes; }
  // Lane l of group g takes the state of its integrator (just reset) / becomes empty.
  void load(int g, int lane);
  void clear(int g, int lane);
  // The lane's integrator gets the lane's state, for the bookkeeping.
  void sync(int g, int lane);
  // Up to k steps of every lane of group g (LaneStepFn), the steps done; lanes(g).failed on a
  // runaway overlap. sink: stop once a lane has been in contact kRestingEvaluations times in a
  // row (then sink_resting(g)).
  std::int64_t step(int g, std::int64_t k, bool plain, bool sink) {
    groups_[g].params.sink_at_run = sink ? kRestingEvaluations : 0.0;
    return kernel_.step(*groups_[g].lanes, groups_[g].params, k, plain);
  }
  // A group below g has a lane not in contact kRestingEvaluations times in a row, or empty.
  bool room_below(int g) const;
  // Each rod of group g in contact for kRestingEvaluations evaluations in a row changes places
  // with the rod of a lower group that has been in contact least (or an empty lane), in the
  // lowest group that has one not in contact as long. Between the groups' kernel calls only: a
  // group's call ends at its next event or, when a lower group has room, in the step in which
  // one of its rods reaches kRestingEvaluations. Measured (n = 11, AVX2): 2 and 4 alike, 8 1%
  // slower.
  static constexpr double kRestingEvaluations = 4;
  void sink_resting(int g);

 private:
  struct Group {
    std::unique_ptr<RodLanes> lanes;
    LaneParams params;             // the task's constants, with this group's rebuild context
    std::vector<double> slot_buf;  // the lanes' candidates (RodLanes::cx...), 64-byte aligned
    int capacity = 0;              // slots allocated
    RodBlock* block = nullptr;
    int g = 0;
  };
  static void rebuild(void* ctx, int lane);
  void copy_candidates(int g, int lane);
  void reserve_slots(int g, int slots);
  void update_slots(int g);
  void swap_lanes(int ga, int la, int gb, int lb);

  LaneKernel kernel_;
  std::vector<RodIntegrator> integ_;  // one per holder
  int n_groups_ = 1;
  std::array<Group, kMaxGroups> groups_;
  std::array<std::array<int, kMaxLanes>, kMaxGroups> holder_{};
};

// Runs the rods of task.res->rods (rod task.rod_begin + i) in blocks: the same results as the
// scalar path, committed in rod order. Returns false on a numerical failure of any rod: the
// caller then runs the task on the scalar path, which reports it exactly.
bool run_rods_block(const BedImageGrid& grid, const DynamicsParams& dyn, const RodRunTask& task,
                    const std::function<RodState(std::int64_t)>& start,
                    const RodProgress& progress);

}  // namespace rodperc
