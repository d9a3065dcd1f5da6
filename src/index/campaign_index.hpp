#pragma once
// The index of a campaign (docs/physics.md section 8; the layout and every definition:
// docs/index.md).
//
//   std::vector<index::IndexTask> tasks = ...;           // every row: its result when finished
//   index::StoreIndex idx = index::build_index(tasks);   // the tables
//   store::write_index(path, idx.tables, summary);       // into the store's /index group
//
// Tables (one row each):
//   tasks      per finished task;
//   groups_n   per (R, L*, n, mu), pooled over seeds;
//   groups     per (R, L*, mu), pooled over seeds, at the paper's n (auto_constituents) when
//              the (R, L*, mu) has tasks at it, else over every n; an n series stays in
//              groups_n, and n_series, vp_n_chi2_dof, lambda_n_chi2_dof check the paper's
//              n-independence;
//   critical   per (R, mu): L*_c and c from lambda/d_L = c/(L* - L*_c) over the trapping groups;
// Tasks of different friction coefficients mu are never pooled: mu is a key of every table.
//   excluded   tasks left out (pending, failed, corrupt) with the reason;
//   unfitted   every quantity that could not be computed, with the reason.
// A quantity that cannot be computed is NaN with a reason string in its `<name>_reason`
// column and a line in StoreIndex::unfitted; no number is ever made up.
// Physics result types only: no HDF5, no MPI.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/table.hpp"
#include "dem/task.hpp"
#include "index/percolation_velocity.hpp"
#include "index/stopping.hpp"
#include "index/stopping_speed.hpp"
#include "index/trapping.hpp"

namespace rodperc::index {

constexpr int kIndexVersion = 3;  // 3: mu, a key of every table

struct IndexParams {
  double R_p = 4.5;  // collapse v_p / sqrt(R - R_p)
  // Pore-throat threshold sqrt(3)/(2 - sqrt(3)): at R <= R_t spheres trap too, every length
  // traps and no critical length bounds a passing regime, so L*_c is fitted only above it.
  double R_t = 1.7320508075688772 / (2 - 1.7320508075688772);
  TrapLengthParams trap;
  RegimeParams regime;
  CriticalLengthParams critical;
  PercolationVelocityParams vp;
  StoppingParams stop;             // the model fit (s_d_model)
  StoppingSpeedParams stop_speed;  // the primary s_d
  int max_curve_points =
      400;                    // z_bar(tau) and the aligned stopping curve: at most this many points
  int trapfrac_points = 101;  // N_trap(D)/N on this many depths from 0 to the deepest trap
};

// One row of the store's task table, as the index sees it.
struct IndexTask {
  int row = 0;
  std::string id;
  std::string state = "done";  // "done", "failed", "pending", "corrupt": only "done" is indexed
  std::string detail;          // failure / corruption reason
  // Grouping keys, compared exactly and written to /index as given: /tasks/R and /tasks/Lstar
  // (Lstar_key(A, R)) as stored, so that /index joins /tasks on equality.
  double R = 0, Lstar = 0;
  int n = 0;
  double mu = 0;  // sliding friction coefficient, a grouping key
};

// Reads one done task's result (the index needs the rods, /perc and the z trajectories).
using TaskLoader = std::function<TaskResult(const IndexTask&)>;

struct Unfitted {
  std::string table, key, quantity, reason;
};

struct StoreIndex {
  std::vector<Table> tables;       // tasks, groups_n, groups, critical, excluded, unfitted
  std::vector<Unfitted> unfitted;  // groups_n, groups and critical first, then tasks
  IndexParams params;
  int tasks_used = 0, tasks_excluded = 0;
  const Table* find(const std::string& name) const;
};

// Loads the tasks of one (R, L*) at a time (memory: one group's trajectories).
StoreIndex build_index(const std::vector<IndexTask>& tasks, const TaskLoader& load,
                       const IndexParams& p = {});
// In-memory results (tests): task i is row i, every one done.
StoreIndex build_index(const std::vector<TaskResult>& results, const IndexParams& p = {});

// P(theta)/sin(theta) of a histogram of a polar angle over [lo, hi] degrees in equal bins: the
// fraction of counts in bin k over (cos theta_k - cos theta_{k+1}); 1 for an isotropic axis
// folded to [0, 90], 1/2 for isotropic points on a sphere over [0, 180] (the paper's
// normalisation, integral of P over [0, pi] = 1). NaN when the histogram is empty.
std::vector<double> density_over_sin(const std::vector<std::int64_t>& hist, double lo_deg,
                                     double hi_deg);

}  // namespace rodperc::index
