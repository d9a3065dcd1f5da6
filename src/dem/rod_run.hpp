#pragma once
// The bookkeeping of one rod in run_task (docs/physics.md sections 6-8), apart from the
// integration: after every step it feeds the TrapDetector, the ArrestTracker ticks, the
// trajectory samples and the PercolatingSampler, and checks for numerical failure, reading the
// rod through its RodView. Every width of the step drives it (src/dem/rod_block.hpp), so a rod's
// result is the same whichever width integrated it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "dem/arrest_tracker.hpp"
#include "dem/percolating_sampler.hpp"
#include "dem/percolation_run.hpp"
#include "dem/rod_view.hpp"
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

// Rod ir (rod index `rod`) of the task: its percolating samples before t_arrest into its own
// share RodResult::perc, its sampled contact points appended to the task's (so the points must
// be committed in rod order: combine_rods and the store's per-rod slots count on it).
void commit_rod(PercolatingSampler& perc, double t_arrest_T, const RodRunTask& task,
                std::int64_t rod, int ir);

class RodRun {
 public:
  explicit RodRun(const RodRunTask& task);

  // Starts rod rod_begin + ir: `view` shows it at its initial state.
  void begin(int ir, const RodView& view);

  // The rod integrates another step (not failed, not frozen, steps left).
  bool running() const { return !failed_ && !confirmed_ && step_ < task_.sampling.n_steps; }
  // Steps ahead whose bookkeeping is only the trap window's |v_z| sum: no sample, arrest tick or
  // bin end, not stopped, and not the last step.
  std::int64_t plain_steps() const {
    if (td_.state() != TrapDetector::State::Moving) return 0;
    return std::min({to_sample_ - 1, to_tick_ - 1, td_.steps_to_bin_end() - 1,
                     task_.sampling.n_steps - step_ - 1});
  }
  bool entered() const { return rr_->entry_time_T >= 0; }
  TrapDetector& trap_detector() { return td_; }
  // k plain steps were taken (their |v_z| already added to trap_detector().bin_sum());
  // entry_iter: the one (1..k) after which the centre first went below z = 0, 0 if none.
  void advance_plain(std::int64_t k, std::int64_t entry_iter);
  // The bookkeeping of the step just taken (`ok`: false after a runaway overlap). Inline for the
  // common step (the scalar path calls it every step): moving, no bin end, tick or sample; it
  // does what after_event does for such a step, in the same order.
  void after_step(const RodView& view, bool ok) {
    if (!ok || td_.state() != TrapDetector::State::Moving || td_.steps_to_bin_end() <= 1 ||
        to_tick_ <= 1 || to_sample_ <= 1) {
      after_event(view, ok);
      return;
    }
    const RodState& s = view.state();
    const std::int64_t step = ++step_;
    if (rr_->entry_time_T < 0 && s.r[2] < 0)
      rr_->entry_time_T = static_cast<double>(step) * task_.g->dt_T;
    td_.feed_vz(step, s.r[2], std::fabs(s.v[2]));  // not the bin's last step
    --to_tick_;
    --to_sample_;
  }

  bool failed() const { return failed_; }
  const std::string& failure_reason() const { return why_; }
  int index() const { return ir_; }
  std::int64_t rod() const { return rod_; }

  // The rod's results once it stopped running (not failed); returns its arrest time, before
  // which its percolating samples count (commit them in rod order: commit()).
  double finish(const RodView& view);
  void commit(double t_arrest_T) { commit_rod(perc_, t_arrest_T, task_, rod_, ir_); }
  PercolatingSampler& sampler() { return perc_; }

 private:
  void after_event(const RodView& view, bool ok);
  void sample(const RodView& view, int j);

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
