#include "app/campaign_input.hpp"

#include <cstdio>
#include <utility>

#include "campaign/agreement.hpp"
#include "core/error.hpp"
#include "store/store.hpp"
#include "sweep/manifest.hpp"

namespace rodperc::app {

CampaignInput read_campaign_input(const CampaignInputRequest& req, MPI_Comm comm) {
  using From = CampaignInputRequest::From;
  // The sweep (and manifest) text: from the files, or from the store on a resume. Rank 0
  // reads, everyone parses the same text.
  std::string sweep_text, manifest_text, source;
  campaign::on_root_agreed(
      comm,
      [&] {
        if (req.from == From::Resume) {
          store::StoreReader r(req.path);
          sweep_text = r.meta("sweep");
          manifest_text = r.meta("manifest");
          if (sweep_text.empty())
            throw InputError("--resume " + req.path +
                             ": the store records no sweep (a single-task store?)");
          source = req.path + ":/meta/sweep";
        } else if (req.from == From::Manifest) {
          std::FILE* f = std::fopen(req.path.c_str(), "rb");
          if (!f) throw InputError("--manifest " + req.path + ": cannot be read");
          char buf[65536];
          for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
            manifest_text.append(buf, n);
          std::fclose(f);
          source = req.path;
          (void)parse_manifest(manifest_text, source);  // validates every entry
        } else {
          (void)SweepSpec::from_file(req.path);  // validates with JSON paths
          std::FILE* f = std::fopen(req.path.c_str(), "rb");
          char buf[65536];
          for (std::size_t n; f && (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
            sweep_text.append(buf, n);
          if (f) std::fclose(f);
          source = req.path;
        }
      },
      "sweep: ");
  campaign::bcast_string(sweep_text, comm);
  campaign::bcast_string(manifest_text, comm);
  campaign::bcast_string(source, comm);

  CampaignInput in;
  if (!manifest_text.empty()) {
    Manifest m = parse_manifest(manifest_text, source);
    in.spec = std::move(m.sweep);
    in.table = std::move(m.table);
    in.manifest_text = manifest_text;
  } else {
    in.spec = SweepSpec::parse(sweep_text, source);
    in.table = expand(in.spec);
  }
  for (Task& t : in.table.tasks) t.input.dem_path = req.dem_path;
  return in;
}

}  // namespace rodperc::app
