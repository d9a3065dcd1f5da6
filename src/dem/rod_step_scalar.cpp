// The one rod step for one rod at a time (width 1): the reference path, compiled with
// -ffp-contract=off like the vector widths, so it is bitwise their lanes by construction.
#include "dem/rod_step.hpp"

namespace rodperc {
LaneKernel lane_kernel_scalar() { return lane_kernel_of<ScalarLanes>("scalar"); }
}  // namespace rodperc
