// rodperc bed: build a bed with the paper's protocol, import one, or export one.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/bed_file_job.hpp"
#include "bed/bed_text_io.hpp"
#include "cli/args.hpp"
#include "cli/bed_check_option.hpp"
#include "cli/commands.hpp"
#include "cli/progress_report.hpp"
#include "core/error.hpp"
#include "store/bed_file.hpp"

namespace rodperc::cli {

namespace {

void report(const Bed& bed, const std::string& out) {
  std::printf("rodperc bed: wrote %s: bed %s, %zu spheres, box %.6g x %.6g x %.6g d_L, phi %.6f\n",
              out.c_str(), bed.id.c_str(), bed.size(), bed.box.Lx_d_L, bed.box.Ly_d_L,
              bed.box.Lz_d_L, bed.packing_fraction());
}

}  // namespace

int cmd_bed(const std::vector<std::string>& argv) {
  Args a(
      "bed",
      "rodperc bed (--seed S [--n-bed N] | --import FILE | --export FILE [--format text|h5]) --out "
      "FILE",
      "Builds the bed of a seed with the paper's protocol (docs/physics.md section 5: random "
      "start\n"
      "at phi 0.1, affine compression to 0.65, decompression to 0.60, relaxation, freeze),\n"
      "imports a bed made elsewhere, or exports one. Bed files are HDF5 (docs/store_layout.md,\n"
      "\"Beds\"), with the bed's statistics (phi, g(r), nearest-neighbour gaps, largest overlap).\n"
      "Text beds: '#' comment lines, a line 'box Lx Ly Lz', then one sphere per line 'x y z [d]'\n"
      "(units of d_L; whitespace or commas; d defaults to 1).");
  a.option("--seed", "S", "build the bed of this seed")
      .option("--n-bed", "N", "spheres of the built bed", "3000")
      .option("--phi-final", "PHI", "final packing fraction of the built bed", "0.60")
      .flag("--boundary-only", "scale the box only, not the positions (default: affine)")
      .option("--import", "FILE", "a text bed or an HDF5 bed/store to convert into a bed file")
      .option("--export", "FILE", "a bed file or store whose bed to write out")
      .option("--bed-id", "ID", "which bed of a store holding several (for --import/--export)");
  add_allow_overlap_option(a)
      .option("--format", "text|h5", "format written by --export", "text")
      .option("--out", "FILE", "the file to write (--export --format text: - for stdout)")
      .flag("--force", "replace an existing --out file (never a campaign store)")
      .flag("--quiet", "no progress or final line")
      .option("--log", "FILE", "append the progress of a build to FILE with UTC time stamps");
  if (!a.parse(argv)) return 0;
  const int modes =
      (a.has("--seed") ? 1 : 0) + (a.has("--import") ? 1 : 0) + (a.has("--export") ? 1 : 0);
  if (modes != 1) a.fail("give exactly one of --seed, --import and --export");
  if (!a.has("--seed")) {
    for (const char* o : {"--n-bed", "--phi-final", "--boundary-only"})
      if (a.has(o)) a.fail(std::string(o) + " applies to --seed only");
  }
  if (!a.has("--export") && a.has("--format")) a.fail("--format applies to --export only");
  if (a.has("--seed") && a.has("--allow-overlap"))
    a.fail("--allow-overlap applies to --import and --export only");
  const BedCheck check = bed_check_option(a);
  const std::string out = a.str("--out");
  const bool quiet = a.has("--quiet");
  const OutputRequest req{
      out, "bed", "--out", a.has("--force"), {a.str("--import", ""), a.str("--export", "")}, {}};
  app::BedJob job;
  job.input = a.str("--import", a.str("--export", ""));
  job.bed_id = a.str("--bed-id", "");
  job.check = check;
  job.out = req;
  if (a.has("--seed")) {
    job.source = app::BedJob::Source::Build;
    job.protocol.seed = a.u64("--seed", 1);
    job.protocol.n_bed = static_cast<int>(a.integer("--n-bed", 3000, 1, 100000000));
    job.protocol.phi_final = a.number("--phi-final", job.protocol.phi_final);
    job.protocol.affine = !a.has("--boundary-only");
  } else if (a.has("--import")) {
    job.source = app::BedJob::Source::Import;
  } else {
    job.source = app::BedJob::Source::Export;
    const std::string fmt = a.str("--format", "text");
    if (fmt != "text" && fmt != "h5") a.fail("--format must be text or h5, got '" + fmt + "'");
    if (out == "-") {
      if (fmt != "text") a.fail("--out - (stdout) is for --format text only");
      std::cout << bed_text(store::load_bed_file(job.input, job.bed_id, check));
      std::cout.flush();
      return 0;
    }
    job.text = fmt == "text";
  }
  // Opened at the build's first line, after the protocol and the output were checked (a
  // refusal leaves no log behind); an import or export reports nothing before its last line.
  std::unique_ptr<ProgressReport> progress;
  const auto report_to = [&]() -> ProgressReport& {
    if (!progress)
      progress = std::make_unique<ProgressReport>("rodperc bed", quiet, a.str("--log", ""));
    return *progress;
  };
  const app::BedProgress shown{[&](const std::string& s) { report_to().line(s); },
                               [&](const std::string& s) { report_to().update(s); }};
  const Bed bed = app::write_bed_file(job, shown);
  if (!quiet) report(bed, out);
  return 0;
}

}  // namespace rodperc::cli
