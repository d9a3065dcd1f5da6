#pragma once
// One unit of work as the master plans and hands it out (protocol.hpp's Unit).
#include <cstdint>

#include "campaign/protocol.hpp"

namespace rodperc::campaign {

struct WorkUnit {
  int row = 0;
  Unit unit = Unit::Whole;
  int rod_begin = 0, rod_end = 0;
  std::int64_t cost = 0;  // estimated rod-steps
};

}  // namespace rodperc::campaign
