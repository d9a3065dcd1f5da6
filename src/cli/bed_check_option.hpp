#pragma once
// --allow-overlap D, shared by `rodperc bed --import/--export`, `rodperc run --bed` and
// `rodperc pores`: how far two spheres of a bed that comes from a file may interpenetrate
// (check_bed, docs/errors.md). Without it a pair may overlap by 1e-3 of its smaller diameter,
// which every bed the protocol builds at the paper's phi_final meets (a bed file whose origin is
// the protocol: up to half the smaller diameter, as past jamming its overlaps are the physics).
#include <string>

#include "bed/bed_check.hpp"
#include "cli/args.hpp"

namespace rodperc::cli {

inline Args& add_allow_overlap_option(Args& a) {
  return a.option("--allow-overlap", "D",
                  "accept a bed read from a file whose spheres overlap by up to D d_L (default: "
                  "1e-3 of the smaller diameter of each pair; a bed built by rodperc's "
                  "protocol: half the smaller diameter)");
}

inline BedCheck bed_check_option(const Args& a) {
  BedCheck c;
  if (a.has("--allow-overlap")) {
    c.allow_overlap_d_L = a.number("--allow-overlap");
    if (!(c.allow_overlap_d_L >= 0 && c.allow_overlap_d_L <= kMaxDiameter_d_L))
      a.fail("--allow-overlap = " + a.str("--allow-overlap") +
             " is invalid: need 0 <= D <= 100 d_L");
  }
  return c;
}

}  // namespace rodperc::cli
