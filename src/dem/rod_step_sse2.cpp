// The one rod step compiled for sse2: CMakeLists.txt gives this file its instruction-set flags
// and -ffp-contract=off.
#define RODPERC_LANES_XSIMD
#include "dem/rod_step.hpp"

namespace rodperc {
LaneKernel lane_kernel_sse2() { return lane_kernel_of<SimdLanes<xsimd::sse2>>("sse2"); }
}  // namespace rodperc
