#pragma once
// SIMD across rods (issue 12). Rods never interact, so a block of them, one per lane of a
// vector register, takes its steps together: the rigid-body update and the capsule filter of
// the candidate slots run for every lane at once, with masks (src/dem/rod_block_kernel.hpp);
// a lane whose rod is in free flight just rides along. Lanes are refilled as rods freeze or end.
// The per-rod bookkeeping stays per lane (RodRun), on a RodIntegrator per lane that holds the
// lane's candidate list and, when the bookkeeping needs it, its state: between events (sample,
// arrest tick, trap-window bin end) the kernel runs the steps without leaving it.
// Results: bitwise those of the scalar path, rod by rod, whatever rods share a block.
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

// The lanes of one block and, per lane, the RodIntegrator that owns its candidate list.
class RodBlock {
 public:
  RodBlock(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& dyn,
           LaneKernel kernel);

  int width() const { return kernel_.width; }
  RodIntegrator& integrator(int lane) { return lanes_integ_[lane]; }
  RodLanes& lanes() { return *lanes_; }
  // Lane l takes the state of integrator(l) (just reset) / becomes empty.
  void load(int lane);
  void clear(int lane);
  // integrator(l) gets the lane's state, for the bookkeeping.
  void sync(int lane);
  // k steps of every lane; false on a runaway overlap.
  bool step(std::int64_t k, bool plain) {
    kernel_.step(*lanes_, params_, k, plain);
    return lanes_->failed == 0;
  }

 private:
  static void rebuild(void* ctx, int lane);
  void copy_candidates(int lane);
  void reserve_slots(int slots);

  LaneKernel kernel_;
  std::vector<RodIntegrator> lanes_integ_;
  std::unique_ptr<RodLanes> lanes_;
  LaneParams params_;
  std::vector<double> slot_buf_;  // the lanes' candidates (RodLanes::cx...), 64-byte aligned
  int capacity_ = 0;              // slots allocated
};

// Runs the rods of task.res->rods (rod task.rod_begin + i) in blocks: the same results as the
// scalar path, committed in rod order. Returns false on a numerical failure of any rod: the
// caller then runs the task on the scalar path, which reports it exactly.
bool run_rods_block(const BedImageGrid& grid, const DynamicsParams& dyn, const RodRunTask& task,
                    const std::function<RodState(std::int64_t)>& start,
                    const RodProgress& progress);

}  // namespace rodperc
