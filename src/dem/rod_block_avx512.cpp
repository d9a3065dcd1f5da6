// The lane step compiled for avx512: CMakeLists.txt gives this file its instruction-set flags
// and -ffp-contract=off.
#include "dem/rod_block_kernel.hpp"

RODPERC_LANE_KERNEL(avx512, avx512f)
