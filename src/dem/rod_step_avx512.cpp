// The one rod step compiled for avx512: CMakeLists.txt gives this file its instruction-set flags
// and -ffp-contract=off.
#define RODPERC_LANES_XSIMD
#include "dem/rod_step.hpp"

namespace rodperc {
LaneKernel lane_kernel_avx512() { return lane_kernel_of<SimdLanes<xsimd::avx512f>>("avx512"); }
}  // namespace rodperc
