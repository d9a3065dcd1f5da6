#pragma once
// `rodperc export`: one task of a store as VTK files for ParaView (the bed, the rods at the
// sampled times, the time series and a README.txt on what is exact and what is reconstructed;
// docs/index.md, "Looking at a task").
#include <cstddef>
#include <limits>
#include <string>

namespace rodperc::vtk {

struct ExportRequest {
  std::string store_path;
  std::string task;    // a task id or a row of the task table; "": the store's only task
  std::string dir;     // the output folder (created)
  bool force = false;  // replace the files of an earlier export in dir
  int every = 0;       // > 0: every K-th sample; else `frames` evenly spaced samples
  long long frames = 201;
  double t_max_T = std::numeric_limits<double>::infinity();  // last time exported [T]
  bool wrap_z = false, wrap_xy = false;  // fold the rods' centres into the periodic box
};

struct ExportReport {
  std::string task_id;
  int row = 0;
  std::size_t bed_spheres = 0, rods = 0, frames = 0;
  int constituents = 0;
  double every = 1, every_T = 0;  // samples between frames on average, and that in T
  std::string exact_note;         // which rods are drawn exactly (also in README.txt)
  bool all_exact = false;
};

// Writes dir/bed.vtp, dir/rods_NNNNN.vtp per frame, dir/task.pvd, dir/rods.pvd and
// dir/README.txt, every file through the output gate (checked before the first is written).
// InputError for a task that is not finished or has no rods, an unknown task, or a dir that
// is a symbolic link.
ExportReport export_task(const ExportRequest& req);

}  // namespace rodperc::vtk
