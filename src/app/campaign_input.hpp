#pragma once
// `rodperc sweep`: what a campaign runs, from a sweep file, a manifest, or the sweep (and
// manifest) a store records when it is resumed; read on rank 0, the same on every rank.
#include <mpi.h>

#include <string>

#include "dem/task.hpp"
#include "sweep/sweep_spec.hpp"
#include "sweep/task_table.hpp"

namespace rodperc::app {

struct CampaignInputRequest {
  enum class From { Sweep, Manifest, Resume };
  From from = From::Sweep;
  std::string path;  // the sweep file, the manifest, or the store resumed
  // Not a task input (bitwise the same results): it applies to this run, resumed or not.
  DemPath dem_path = DemPath::Simd;
};

struct CampaignInput {
  SweepSpec spec;
  TaskTable table;            // every task with the request's dem_path
  std::string manifest_text;  // the manifest's text when the tasks are a manifest's, else ""
};

// Collective on `comm`: rank 0 reads and validates the text, every rank parses the same text.
// InputError on every rank: prefixed "sweep: " for a file that cannot be read or is invalid, or
// a store that records no sweep; the expansion's own (an invalid grid combination) as it is.
CampaignInput read_campaign_input(const CampaignInputRequest& req, MPI_Comm comm);

}  // namespace rodperc::app
