// rodperc export: one task's bed and rods as VTK XML PolyData (.vtp) with a ParaView time
// series (.pvd); the files are written by vtk::export_task (src/export/task_export.hpp).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "export/task_export.hpp"

namespace rodperc::cli {

int cmd_export(const std::vector<std::string>& argv) {
  Args a(
      "export",
      "rodperc export FILE [--task ID] --vtk DIR [--every K | --frames N] [--wrap-z] [--wrap-xy]",
      "Writes one task's bed and rods at the sampled times as VTK XML PolyData (.vtp) and a\n"
      "ParaView collection (DIR/task.pvd, a time series). Traced rods (run.trace_rods; rodperc\n"
      "run traces all) are exact at every frame; for the others only z, theta and v_z are\n"
      "stored per sample and x, y and the azimuth are reconstructed (cell array 'exact' = 0; see\n"
      "DIR/README.txt and docs/index.md).");
  a.positional("FILE", "store written by rodperc run or rodperc sweep")
      .option("--task", "ID",
              "task id or row of the task table (not needed for a single-task store)")
      .option("--vtk", "DIR", "output folder (created)")
      .flag("--force", "replace files of an earlier export in DIR (never a store, nor FILE)")
      .option("--every", "K", "export every K-th sample")
      .option("--frames", "N",
              "exactly N evenly spaced samples, first and last included (all of them when there "
              "are fewer; default 201)")
      .option("--t-max", "T", "last time exported [T]")
      .flag("--wrap-z", "fold the rods' heights into the bed's periodic box [-Lz, 0)")
      .flag("--wrap-xy",
            "fold the rods' centres x, y into the bed's periodic box [0, Lx) x [0, Ly)");
  if (!a.parse(argv)) return 0;
  if (!a.has("--vtk")) a.fail("--vtk DIR is required");
  a.forbid_together("--every", "--frames");
  vtk::ExportRequest req;
  req.store_path = a.str("FILE");
  req.task = a.str("--task", "");
  req.dir = a.str("--vtk");
  req.force = a.has("--force");
  if (a.has("--every")) req.every = static_cast<int>(a.integer("--every", 1, 1000000000));
  if (!a.has("--every")) req.frames = a.integer("--frames", 201, 1, 1000000000);
  req.t_max_T = a.number("--t-max", INFINITY);
  req.wrap_z = a.has("--wrap-z");
  req.wrap_xy = a.has("--wrap-xy");
  const vtk::ExportReport r = vtk::export_task(req);
  std::printf(
      "export: %s task %s (row %d): bed of %zu spheres, %zu rods x %d constituents, %zu frames "
      "(every %.4g "
      "samples, %.4g T) in %s; open %s/task.pvd in ParaView. Exactness: %s%s (see %s/README.txt)\n",
      req.store_path.c_str(), r.task_id.c_str(), r.row, r.bed_spheres, r.rods, r.constituents,
      r.frames, r.every, r.every_T, req.dir.c_str(), req.dir.c_str(), r.exact_note.c_str(),
      r.all_exact
          ? ""
          : ". Untraced rods: exact z, theta, v_z per sample, the whole state at t = 0 and "
            "psi from the trap on; reconstructed: x, y (from t = 0) and psi before the trap",
      req.dir.c_str());
  return 0;
}

}  // namespace rodperc::cli
