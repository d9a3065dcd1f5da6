#pragma once
// The /beds/<id>/pores group (docs/store_layout.md, "Pore network"): the pore network of a bed
// (src/pores), written serially into a bed file or a closed store, after the bed exists.
//
// Campaign stores are created with their whole layout and metadata never change while a sweep
// runs (parallel HDF5: every metadata operation would have to be collective); the pore group
// has sizes known only once the network is built, so it is not part of that layout. Like
// /index, it is written afterwards by `rodperc pores STORE --write`, with the POSIX driver and
// an exclusive flock: into /beds/<id>/pores.tmp, then renamed onto /beds/<id>/pores. The bed's
// own datasets and completion record are not touched.
#include <string>
#include <vector>

#include "pores/percolation.hpp"
#include "pores/pore_network.hpp"
#include "pores/pore_stats.hpp"

namespace rodperc::store {

struct PoresRecord {
  const pores::PoreNetwork* network = nullptr;
  pores::PoreSummary summary;
  pores::Bottleneck bottleneck;
  std::vector<pores::TrapDepthPrediction> trapping;  // one per R
  double max_overlap_d_L = 0;
  double overlap_tolerance_d_L = 0;
  std::uint64_t walk_seed = 0;
};

// The bed ids of a bed file or a store (/beds/ids).
std::vector<std::string> bed_ids_h5(const std::string& path);

// Replaces /beds/<bed_id>/pores of the bed file or store at `path`, in place, as a store writer
// (update_in_place.hpp: the writer lock, the space reserved first, the group written under
// pores.tmp and moved into place). InputError when it is not a bed file or store or has no
// such bed; RuntimeFailure when it cannot be written or another writer holds it.
void write_pores_group(const std::string& path, const std::string& bed_id, const PoresRecord& rec);
// The same without lock or reservation, for a file nobody else can see yet (the temporary file
// of a new output).
void add_pores_group(const std::string& path, const std::string& bed_id, const PoresRecord& rec);

// R_perc of /beds/<bed_id>/pores (NaN when the group is absent).
double read_pores_R_perc(const std::string& path, const std::string& bed_id);

}  // namespace rodperc::store
