#pragma once
// What a campaign is asked to do (Options) and what it did (Outcome): run_campaign's input and
// output (campaign.hpp), also counted by the loops that dispatch its units (loops.hpp).
#include <string>

namespace rodperc::campaign {

struct Options {
  std::string store_path;
  bool must_exist = false;    // --resume: refuse to create
  bool retry_failed = false;  // also rerun tasks recorded as failed
  bool allow_code_version_change = false;
  double progress_interval_s = 60;  // non-terminal progress lines
  bool progress_tty = false;
  bool quiet = false;
  std::string manifest_text;  // stored as /meta/manifest when the store is created
};

struct Outcome {
  int total = 0;  // tasks in the store selected for this run
  int done = 0;   // done after the run (including earlier runs)
  int failed = 0;
  int pending = 0;  // still unfinished (interrupted)
  int ran = 0;      // tasks computed by this run
};

}  // namespace rodperc::campaign
