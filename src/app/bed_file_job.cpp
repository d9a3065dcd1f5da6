#include "app/bed_file_job.hpp"

#include <chrono>
#include <cstdio>

#include "bed/bed_text_io.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "store/bed_file.hpp"
#include "store/hdf5_output.hpp"

namespace rodperc::app {

namespace {

// The output's rules checked before the work (a build takes minutes): the probe's temporary
// file and lock go when it does.
void check_output_early(const OutputRequest& req, bool hdf5) {
  if (hdf5)
    store::Hdf5Output probe(req);
  else
    OutputFile probe(req);
}

Bed build(const BedProtocol& p, const Material& mat, const BedProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  progress.line("building the bed of seed " + std::to_string(p.seed) + " (" +
                std::to_string(p.n_bed) + " spheres)");
  Bed bed = build_bed(p, mat, nullptr, [&](const char* stage, double phi, long steps) {
    char b[160];
    std::snprintf(b, sizeof b, "%s, phi %.4f, %ld steps, %.0f s", stage, phi, steps,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    progress.update(b);
  });
  progress.line("built in " +
                std::to_string(static_cast<long>(
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())) +
                " s");
  return bed;
}

}  // namespace

Bed write_bed_file(const BedJob& job, const BedProgress& progress) {
  const Material mat;
  switch (job.source) {
    case BedJob::Source::Build: {
      try {
        validate_bed_protocol(job.protocol);
      } catch (const InputError& e) {
        throw InputError("bed: " + std::string(e.what()));
      }
      check_output_early(job.out, true);
      const Bed bed = build(job.protocol, mat, progress);
      store::write_bed_h5(bed, job.out, &mat);
      return bed;
    }
    case BedJob::Source::Import: {
      check_output_early(job.out, true);
      const Bed bed = store::load_bed_file(job.input, job.bed_id, job.check);
      store::write_bed_h5(bed, job.out);
      return bed;
    }
    case BedJob::Source::Export:
      break;
  }
  check_output_early(job.out, !job.text);
  const Bed bed = store::load_bed_file(job.input, job.bed_id, job.check);
  if (job.text)
    write_bed_text(bed, job.out);
  else
    store::write_bed_h5(bed, job.out);
  return bed;
}

}  // namespace rodperc::app
