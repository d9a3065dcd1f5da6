#include "export/vtk_writer.hpp"

#include <cstdio>
#include <ostream>
#include <sstream>

namespace rodperc::vtk {

namespace {

std::string g6(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", x);
  return b;
}

void write_array(std::ostream& os, const std::string& name, const std::vector<double>& v,
                 const char* type, int components = 1, bool field = false) {
  os << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
  if (components > 1) os << " NumberOfComponents=\"" << components << "\"";
  // VTK's reader needs the tuple count of field data (else it reads an empty array).
  if (field) os << " NumberOfTuples=\"" << v.size() / static_cast<std::size_t>(components) << "\"";
  os << " format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < v.size(); ++i)
    os << g6(v[i]) << ((i + 1) % 12 == 0 ? "\n          " : " ");
  os << "\n        </DataArray>\n";
}

void write_ints(std::ostream& os, const std::string& name, const std::vector<std::int64_t>& v) {
  os << "        <DataArray type=\"Int64\" Name=\"" << name << "\" format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < v.size(); ++i)
    os << v[i] << ((i + 1) % 20 == 0 ? "\n          " : " ");
  os << "\n        </DataArray>\n";
}

}  // namespace

std::string vtp_text(const PolyFile& p) {
  std::ostringstream os;
  const std::size_t np = p.xyz.size() / 3, nc = p.offsets.size();
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\" "
        "header_type=\"UInt64\">\n";
  if (!p.comment.empty()) os << "<!-- " << p.comment << " -->\n";
  os << "  <PolyData>\n";
  if (std::isfinite(p.time)) {
    os << "    <FieldData>\n";
    write_array(os, "TimeValue", {p.time}, "Float64", 1, true);
    if (std::isfinite(p.traced_rods))
      write_array(os, "traced_rods", {p.traced_rods}, "Float64", 1, true);
    os << "    </FieldData>\n";
  }
  os << "    <Piece NumberOfPoints=\"" << np << "\" NumberOfVerts=\"" << (p.lines ? 0 : nc)
     << "\" NumberOfLines=\"" << (p.lines ? nc : 0)
     << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  os << "      <Points>\n";
  write_array(os, "Points", p.xyz, "Float64", 3);
  os << "      </Points>\n      <PointData>\n";
  for (const auto& [n, v] : p.point_data) write_array(os, n, v, "Float64");
  os << "      </PointData>\n      <CellData>\n";
  for (const auto& [n, v] : p.cell_data) write_array(os, n, v, "Float64");
  os << "      </CellData>\n";
  os << "      <" << (p.lines ? "Lines" : "Verts") << ">\n";
  write_ints(os, "connectivity", p.connectivity);
  write_ints(os, "offsets", p.offsets);
  os << "      </" << (p.lines ? "Lines" : "Verts") << ">\n";
  os << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return os.str();
}

std::string pvd_text(const std::vector<Frame>& frames, const std::string& bed_file) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n"
        "  <Collection>\n";
  const bool with_bed = !bed_file.empty();
  for (const Frame& f : frames) {
    if (with_bed)
      os << "    <DataSet timestep=\"" << g6(f.time) << "\" group=\"\" part=\"0\" file=\""
         << bed_file << "\"/>\n";
    os << "    <DataSet timestep=\"" << g6(f.time) << "\" group=\"\" part=\"" << (with_bed ? 1 : 0)
       << "\" file=\"" << f.file << "\"/>\n";
  }
  os << "  </Collection>\n</VTKFile>\n";
  return os.str();
}

}  // namespace rodperc::vtk
