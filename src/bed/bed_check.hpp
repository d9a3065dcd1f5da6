#pragma once
// What makes a bed a bed (docs/errors.md): the limits every bed read from a file (text or HDF5)
// must meet before anything runs on it. A bed file or text bed can hold any numbers;
// these are the ones rodperc's grids, contact laws and pore geometry are written for. Lengths
// in d_L.
#include <cstddef>
#include <string>
#include <vector>

#include "bed/bed.hpp"

namespace rodperc {

// The box: the neighbour grid has a cell per bed diameter, so a side of 1e9 would need 1e27
// cells.
constexpr double kMaxBoxSide_d_L = 1000.0;
constexpr double kMaxBoxVolume_d_L3 = 1e8;  // about 1e8 spheres
// Diameters are in units of d_L (about 1): a sphere wider than the box overlaps its own images,
// a huge one makes the neighbour search visit the whole image lattice, and one below 1e-3 d_L,
// far finer than any bed sphere or rod constituent the model is for, only makes the contact grid
// and the pore geometry ill-conditioned (1e-300 underflows r^2).
constexpr double kMinDiameter_d_L = 1e-3;
constexpr double kMaxDiameter_d_L = 100.0;
// Beds made elsewhere: a pair may overlap by this fraction of the smaller diameter. The
// protocol's beds at phi_final 0.60 overlap by at most 7e-5 d_L after decompression
// (docs/PORES.md), so every such bed passes with a margin above ten.
constexpr double kDefaultOverlapFraction = 1e-3;
// Beds built by rodperc's protocol (origin "protocol") overlap as much as their recorded
// protocol makes them (phi_final = phi_max = 0.65, past jamming: 0.012 d_L); only a centre
// inside the other sphere is refused.
constexpr double kProtocolOverlapFraction = 0.5;

struct BedCheck {
  // Overlap of a pair, (d_i + d_j) / 2 - |r_ij|, accepted up to this many d_L; negative: the
  // default, a fraction of the pair's smaller diameter (kDefaultOverlapFraction, or
  // kProtocolOverlapFraction for a bed whose origin is "protocol").
  double allow_overlap_d_L = -1;
  // The option that sets allow_overlap_d_L, named in the refusal ("--allow-overlap").
  std::string option = "--allow-overlap";
};

// Where sphere i comes from, for messages: "FILE:LINE" of a text bed (lines[i]) or "FILE: sphere
// i" (indices from 0) of a bed file.
struct BedSource {
  std::string name;
  std::vector<long> lines;  // empty: no file lines
  std::string where(std::size_t i) const;
};

// The largest pair overlap beyond the tolerance, found with a cell grid in O(N).
struct OverlapFinding {
  long pairs_beyond = 0;  // pairs that overlap by more than their tolerance
  std::size_t i = 0, j = 0;
  double overlap_d_L = 0, allowed_d_L = 0;  // of the worst pair (largest overlap beyond)
  bool coincident = false;                  // the worst pair shares one centre
};
OverlapFinding find_overlaps(const Bed& bed, const BedCheck& check);

// The box, every diameter, every coordinate (finite and inside the box: x in [0, Lx), z in
// [-Lz, 0), as rodperc stores them), then the overlaps. Throws InputError naming the source (line
// or sphere), the value and the valid range.
void check_bed(const Bed& bed, const BedSource& src, const BedCheck& check = {});

// A coordinate against its valid range [lo, hi) (NaN and infinity refused too): empty when
// fine, otherwise "x = V is outside [lo, hi)" with `what` the coordinate's name.
std::string coordinate_problem(const std::string& what, double v, double lo, double hi);

}  // namespace rodperc
