#include "app/run_one_task.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bed/bed_protocol.hpp"
#include "bed/bed_stats.hpp"
#include "campaign/layout_of.hpp"
#include "campaign/resources.hpp"
#include "core/error.hpp"
#include "core/output_file.hpp"
#include "store/bed_file.hpp"
#include "store/hdf5_output.hpp"
#include "store/layout.hpp"
#include "store/space.hpp"
#include "store/store.hpp"

namespace rodperc::app {

namespace {

// What the task will need, before anything is built: memory for its rods and the store's bytes
// at `out` (InputError / RuntimeFailure naming the keys).
void check_resources(const RunRequest& req) {
  store::BedSlot bs;  // the bed's size before it is loaded: 1 sphere stands for a bed file
  bs.id = req.task.bed.id;
  bs.n_spheres = req.bed_file ? 1 : req.task.bed.protocol.n_bed;
  const store::StoreLayoutSpec est =
      campaign::layout_of_tasks("task", req.material, {req.task}, {bs});
  campaign::Resources res;
  try {
    res = campaign::estimate_resources(est);
  } catch (const InputError& e) {
    throw InputError("run: " + std::string(e.what()));
  }
  campaign::require_memory(res.worker_peak_bytes, 1,
                           "run: --rods " + std::to_string(req.task.input.run.n_rods) +
                               " with --t-end " + req.t_end_text + " (" +
                               std::to_string(res.largest_samples) + " samples per rod)",
                           "lower --rods or --t-end, or raise --sample-dt");
  store::require_space(req.out, res.store.total_bytes, res.store.total_bytes,
                       "run: the store " + req.out);
}

}  // namespace

RunOutcome run_one_task(const RunRequest& req, const RunProgress& progress) {
  const bool given_bed = req.bed_file.has_value();
  // The bed of a file first: one that is not a bed is refused before anything is written.
  Bed bed;
  if (given_bed) bed = store::load_bed_file(*req.bed_file, req.bed_id, req.bed_check);
  check_resources(req);
  // The output gate: an existing `out` only with `force` (locked until replaced), never a
  // campaign store nor the bed file.
  store::Hdf5Output tmp(OutputRequest{
      req.out, "run", "--out", req.force, {given_bed ? *req.bed_file : std::string()}, {}});

  // The bed (an unreadable file: runtime failure).
  progress.begin();
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!given_bed) {
    progress.line("building the bed of seed " + std::to_string(req.task.input.seed) + " (" +
                  std::to_string(req.task.bed.protocol.n_bed) +
                  " spheres; about a minute for 3000)");
    bed = build_bed(req.task.bed.protocol, req.material, nullptr,
                    [&](const char* stage, double phi, long steps) {
                      char b[160];
                      std::snprintf(b, sizeof b, "bed: %s, phi %.4f, %ld steps, %.0f s", stage, phi,
                                    steps, since());
                      progress.update(b);
                    });
    progress.line("bed built in " + std::to_string(static_cast<long>(since())) + " s");
  }
  // The id names the inputs and the bed actually used.
  const Task task = given_bed ? on_given_bed(req.task, bed.id) : req.task;
  const BedStats stats = compute_bed_stats(bed);

  // The store: the one-task campaign layout, the bed, the task (campaign::execute_task: a failed
  // task is recorded with its reason and no data, as in a sweep).
  const store::StoreLayoutSpec spec =
      campaign::layout_of_tasks("task", req.material, {task}, {store::bed_slot(bed)});
  store::StoreWriter w = store::StoreWriter::create(tmp.path(), spec);
  // Its blocks are allocated now: a disk too small fails here, not after the run.
  store::reserve_file(tmp.path(), std::filesystem::file_size(tmp.path()),
                      "run: the store " + req.out);
  w.write_bed(0, bed, stats);

  const int n_rods = task.input.run.n_rods;
  const double t_rods = since();
  RunOutcome o;
  o.task_id = task.id;
  o.execution = campaign::execute_task(w, 0, bed, task.input, 0, [&](int done) {
    const double el = since() - t_rods;
    char b[128];
    std::snprintf(b, sizeof b, "%d/%d rods, %.1f s, eta %.0f s", done, n_rods, el,
                  done > 0 ? el / done * (n_rods - done) : 0.0);
    if (done == n_rods)
      progress.line(b);
    else
      progress.update(b);
  });
  const store::TaskStatus st = w.verify_task(0);
  w.close();
  if (st.state != store::TaskState::Done && st.state != store::TaskState::Failed)
    throw RuntimeFailure("run: the store's task verifies as " +
                         std::string(store::to_string(st.state)) +
                         (st.detail.empty() ? "" : ": " + st.detail));
  tmp.commit();
  return o;
}

}  // namespace rodperc::app
