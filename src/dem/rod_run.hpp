#pragma once
// The bookkeeping of one rod in run_task (docs/physics.md sections 6-8), apart from the
// integration: after every step it feeds the TrapDetector, the ArrestTracker ticks, the
// trajectory samples and the PercolatingSampler, and checks for numerical failure. The scalar
// path (one RodIntegrator, rod after rod) and the SIMD path (a block of rods, src/dem/rod_block)
// both drive it, so a rod's result is the same whichever path integrated it.
#include <cstdint>
#include <string>

#include "dem/arrest_tracker.hpp"
#include "dem/percolating_sampler.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_integrator.hpp"
#include "dem/trap_detector.hpp"

namespace rodperc {

// What every rod of a task shares.
struct RodRunTask {
  const TaskInput* in = nullptr;
  const RodGeometry* g = nullptr;
  TaskResult* res = nullptr;  // rods, trajectories and traces sized for the range
  TaskSampling sampling;
  std::int64_t tick_steps = 1;
  int rod_begin = 0;
};

class RodRun {
 public:
  explicit RodRun(const RodRunTask& task);

  // Starts rod rod_begin + ir: `integ` has just been reset to its initial state.
  void begin(int ir, const RodIntegrator& integ);

  // The rod integrates another step (not failed, not frozen, steps left).
  bool running() const { return !failed_ && !confirmed_ && step_ < task_.sampling.n_steps; }
  // Steps ahead whose bookkeeping is only the trap window's |v_z| sum: no sample, arrest tick or
  // bin end, not stopped, and not the last step.
  std::int64_t plain_steps() const;
  bool entered() const { return rr_->entry_time_T >= 0; }
  TrapDetector& trap_detector() { return td_; }
  // k plain steps were taken (their |v_z| already added to trap_detector().bin_sum());
  // entry_iter: the one (1..k) after which the centre first went below z = 0, 0 if none.
  void advance_plain(std::int64_t k, std::int64_t entry_iter);
  // The bookkeeping of the step just taken (`ok`: RodIntegrator::step's result).
  void after_step(const RodIntegrator& integ, bool ok);

  bool failed() const { return failed_; }
  const std::string& failure_reason() const { return why_; }
  int index() const { return ir_; }
  std::int64_t rod() const { return rod_; }

  // The rod's results once it stopped running (not failed); returns its arrest time, before
  // which its percolating samples count (commit them in rod order: commit()).
  double finish(const RodIntegrator& integ);
  void commit(double t_arrest_T);
  PercolatingSampler& sampler() { return perc_; }

 private:
  void sample(const RodIntegrator& integ, int j);

  RodRunTask task_;
  ArrestTracker arrest_;
  PercolatingSampler perc_;
  TrapDetector td_;
  RodResult* rr_ = nullptr;
  int ir_ = 0;
  std::int64_t rod_ = 0;
  float *tz_ = nullptr, *tth_ = nullptr, *tvz_ = nullptr, *tx_ = nullptr, *ty_ = nullptr;
  float* tu_[3] = {nullptr, nullptr, nullptr};
  double energy0_ = 0;
  std::int64_t step_ = 0, to_sample_ = 0, to_tick_ = 0;
  bool failed_ = false, confirmed_ = false;
  std::string why_;
};

}  // namespace rodperc
