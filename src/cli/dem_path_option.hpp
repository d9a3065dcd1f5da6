#pragma once
// --dem-path simd|scalar, shared by `rodperc run` and `rodperc sweep`: how run_task integrates
// the rods (TaskInput::dem_path). Both paths give bitwise the same results, so the option is
// not part of a task's inputs (nor of its id); the store records which one ran
// (/tasks/dem_lanes).
#include <string>

#include "cli/args.hpp"
#include "dem/task.hpp"

namespace rodperc::cli {

inline Args& add_dem_path_option(Args& a) {
  return a.option("--dem-path", "simd|scalar",
                  "integrate several rods per vector register (simd) or rod after rod (scalar, "
                  "the reference): the same step at two widths, bitwise the same results for "
                  "every contact law and with friction, recorded in /tasks/dem_lanes",
                  "simd");
}

inline DemPath dem_path_option(const Args& a) {
  const std::string v = a.str("--dem-path", "simd");
  if (v != "simd" && v != "scalar") a.fail("--dem-path = " + v + " is invalid: use simd or scalar");
  return v == "simd" ? DemPath::Simd : DemPath::Scalar;
}

}  // namespace rodperc::cli
