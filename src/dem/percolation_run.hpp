#pragma once
// One task (R, L*, n, seed) against a frozen bed: the public entry point of the DEM.
//   Bed bed = make_bed_for_seed(1, 3000, Material{});
//   TaskResult res = run_task(bed, TaskInput{...});
// Rods never interact, so each rod is integrated on its own from t = 0 to t_end (or until it
// is frozen as trapped): its result depends only on (task inputs, bed, rod index), never on
// how many rods run or in which order.
#include <cstdint>
#include <functional>

#include "bed/bed.hpp"
#include "dem/rod_state.hpp"
#include "dem/task.hpp"

namespace rodperc {

// docs/physics.md section 6: centre at z = drop_gap + l/2 (drop_gap = 1 d_L), uniform x, y over the
// box, isotropic axis, at rest. Draws from the stream (seed, rod) only.
RodState initial_rod_state(const PeriodicBox& box, const RodGeometry& geom, std::uint64_t seed,
                           std::int64_t rod, double drop_gap_d_L = 1.0);

// Time sampling of a task: the store sizes its trajectories with exactly these numbers.
struct TaskSampling {
  std::int64_t n_steps = 0;       // ceil(t_end / dt)
  std::int64_t sample_steps = 1;  // steps between samples: max(1, round(sample_dt / dt))
  int n_samples = 0;              // samples per rod, t = 0 included
  double interval_T = 0;          // sample_steps * dt
};
TaskSampling task_sampling(const RunParams& run, const RodGeometry& geom);

// Steps between two arrest ticks: the largest count not longer than arrest_resolution.
std::int64_t arrest_tick_steps(const RunParams& run, const RodGeometry& geom);

// Validates the inputs (InputError) and returns the resolved geometry.
RodGeometry task_geometry(const TaskInput& in);

// Called after each rod with the number of rods done; may be empty.
using RodProgress = std::function<void(int rods_done)>;
// Replaces initial_rod_state (tests place a rod by hand); may be empty.
using InitialState = std::function<RodState(std::int64_t rod)>;

// Runs rods [rod_begin, rod_end) (rod_end < 0: all). A numerical failure (non-finite state,
// runaway overlap) does not throw: the result has status "failed" and the reason.
TaskResult run_task(const Bed& bed, const TaskInput& in, int rod_begin = 0, int rod_end = -1,
                    const RodProgress& progress = {}, const InitialState& initial = {});

}  // namespace rodperc
