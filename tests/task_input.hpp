#pragma once
// A task's inputs in one call, for the tests that build tasks by hand (the rest at defaults).
#include <cstdint>

#include "dem/task.hpp"

namespace rodperc::testing {

inline TaskInput task_input(double R, double A, int n, std::uint64_t seed, int rods,
                            double t_end_T) {
  TaskInput in;
  in.size_ratio = R;
  in.A = A;
  in.n = n;
  in.seed = seed;
  in.run.n_rods = rods;
  in.run.t_end_T = t_end_T;
  return in;
}

}  // namespace rodperc::testing
