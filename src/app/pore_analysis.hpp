#pragma once
// `rodperc pores`: the pore network of each bed of a file (src/pores, docs/PORES.md) with its
// summary as JSON: throat and pore sizes, the percolation threshold R_perc from the bottleneck
// path, the trap depths of the downward walk; optionally stored with the bed.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "bed/bed_check.hpp"
#include "core/output_file.hpp"
#include "pores/pore_network.hpp"

namespace rodperc::app {

struct PoresRequest {
  std::string input;                 // a text bed, a bed file or a store
  std::vector<std::string> bed_ids;  // the beds of `input` analysed ("": its only one)
  BedCheck check;                    // what a bed read from `input` must be
  double overlap_tol_d_L = 0.01;     // largest sphere overlap the pores accept
  std::vector<double> trap_R;        // size ratios of the downward-walk prediction
  int walkers = 2000;                // per R
  double depth_cap_d_L = 50;         // a walker this deep passes
  std::uint64_t seed = 1;            // of the walks
  bool write_in_place = false;       // add /beds/<id>/pores to the HDF5 input itself
  OutputRequest out;                 // path given: a bed file of the bed and its network
};

struct PoresObserver {
  // Before a bed's network is built (minutes on a large bed): the estimated cost; returns the
  // progress callback of that bed.
  std::function<pores::Progress(const Bed&, const pores::PoresCost&)> starting;
  // A bed's summary (keys as `rodperc pores --json`), once it is written where asked.
  std::function<void(const nlohmann::json&)> done;
};

// Bed after bed: refusals name the input file (InputError: a bed that cannot be
// tetrahedralised, spheres overlapping beyond overlap_tol_d_L).
void analyse_pores(const PoresRequest& req, const PoresObserver& observer);

}  // namespace rodperc::app
