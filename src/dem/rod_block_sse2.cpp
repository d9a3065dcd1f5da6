// The lane step compiled for sse2: CMakeLists.txt gives this file its instruction-set flags
// and -ffp-contract=off.
#include "dem/rod_block_kernel.hpp"

RODPERC_LANE_KERNEL(sse2, sse2)
