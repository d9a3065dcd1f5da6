#pragma once
// VTK XML text (ParaView): PolyData files (.vtp) of points with point and cell arrays, and the
// collection file (.pvd) of a time series. Only the format: what goes into a file is the
// caller's (task_export.hpp).
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rodperc::vtk {

// One PolyData file: points with point arrays, cells (verts or polylines) with cell arrays.
struct PolyFile {
  std::vector<double> xyz;
  std::vector<std::pair<std::string, std::vector<double>>> point_data;
  std::vector<std::pair<std::string, std::vector<double>>> cell_data;
  std::vector<std::int64_t> connectivity, offsets;
  bool lines = false;  // cells are polylines (else vertices)
  double time = NAN;
  std::string comment;       // written as an XML comment after the header
  double traced_rods = NAN;  // field data: rods drawn exactly (NaN: not written)
};

// The .vtp text of `p` (ASCII, 7 significant digits).
std::string vtp_text(const PolyFile& p);

// One frame of a time series: its time and the .vtp file of its rods.
struct Frame {
  double time = 0;
  std::string file;
};
// The .pvd collection of `frames`; with `bed_file`, that file is part 0 at every time and the
// frames part 1.
std::string pvd_text(const std::vector<Frame>& frames, const std::string& bed_file = "");

}  // namespace rodperc::vtk
