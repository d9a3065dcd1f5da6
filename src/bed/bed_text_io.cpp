#include "bed/bed_text_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "bed/bed_check.hpp"
#include "bed/bed_protocol.hpp"  // StableHash
#include "core/error.hpp"
#include "core/output_file.hpp"

namespace rodperc {
namespace {

constexpr double kMaxBoxSide = kMaxBoxSide_d_L;
constexpr double kMaxBoxVolume = kMaxBoxVolume_d_L3;
constexpr double kMaxDiameter = kMaxDiameter_d_L;

[[noreturn]] void fail(const std::string& name, long line, const std::string& what) {
  throw InputError(name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

// Whitespace- and comma-separated tokens of a line, comment stripped.
std::vector<std::string> tokens(std::string s) {
  if (auto h = s.find('#'); h != std::string::npos) s.erase(h);
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream is(s);
  std::vector<std::string> t;
  for (std::string w; is >> w;) t.push_back(w);
  return t;
}

double number(const std::string& tok, const std::string& name, long line, const std::string& what) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;  // from_chars rejects a leading '+'
  double v = 0;
  const auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) fail(name, line, what + " '" + tok + "' is not a number");
  if (!std::isfinite(v)) fail(name, line, what + " '" + tok + "' is not finite");
  return v;
}

// Into [0, L) (shift = 0) or [-L, 0) (shift = -L); values already inside are kept bit-exact.
double into(double v, double L, double shift) {
  if (v >= shift && v < shift + L) return v;
  double w = PeriodicBox::wrap(v - shift, L) + shift;
  if (w >= shift + L) return shift;
  if (w >= shift) return w;
  // Far from the box (|v| >> L), L * floor(v / L) can round past v and the wrapped value falls
  // below the box; fmod is exact. Only such values come here: every other result is as before.
  w = std::fmod(v - shift, L);
  if (w < 0) w += L;
  w += shift;
  return (w >= shift && w < shift + L) ? w : shift;
}

std::string shortest(double v) {
  char buf[64];
  const auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  return std::string(buf, p);
}

}  // namespace

std::string bed_content_id(const Bed& bed) {
  StableHash h;
  h.add_string("rodperc-bed-content-v1");
  for (double L : {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L}) h.add_double(L);
  h.add_u64(bed.size());
  for (std::size_t i = 0; i < bed.size(); ++i)
    for (double v : {bed.x[i], bed.y[i], bed.z[i], bed.d[i]}) h.add_double(v);
  return h.hex();
}

Bed read_bed_text_stream(std::istream& in, const std::string& name, const BedCheck& check) {
  Bed bed;
  BedSource src{name, {}};
  bool have_box = false;
  long lineno = 0;
  static const char* axis[3] = {"Lx", "Ly", "Lz"};
  static const char* col[4] = {"x", "y", "z", "d"};
  for (std::string line; std::getline(in, line);) {
    ++lineno;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "box") {
      if (have_box) fail(name, lineno, "a second 'box' line");
      if (t.size() != 4)
        fail(name, lineno,
             "expected 'box Lx Ly Lz' (3 numbers), got " + std::to_string(t.size() - 1));
      double L[3];
      for (int a = 0; a < 3; ++a) {
        L[a] = number(t[a + 1], name, lineno, std::string("box side ") + axis[a]);
        if (!(L[a] > 0))
          fail(name, lineno,
               std::string("box side ") + axis[a] + " = " + t[a + 1] + " must be positive");
        // The neighbour grid has a cell per bed diameter: a side of 1e9 would need 1e27 cells.
        if (L[a] > kMaxBoxSide)
          fail(name, lineno,
               std::string("box side ") + axis[a] + " = " + t[a + 1] + " is too large: at most " +
                   shortest(kMaxBoxSide) + " d_L");
      }
      if (L[0] * L[1] * L[2] > kMaxBoxVolume)
        fail(name, lineno,
             "box volume Lx*Ly*Lz = " + shortest(L[0] * L[1] * L[2]) + " is too large: at most " +
                 shortest(kMaxBoxVolume) + " d_L^3");
      bed.box = PeriodicBox{L[0], L[1], L[2]};
      have_box = true;
      continue;
    }
    if (!have_box) fail(name, lineno, "expected the 'box Lx Ly Lz' line before the spheres");
    if (t.size() != 3 && t.size() != 4)
      fail(name, lineno, "expected 3 or 4 numbers (x y z [d]), got " + std::to_string(t.size()));
    double v[4] = {0, 0, 0, 1.0};
    for (std::size_t k = 0; k < t.size(); ++k)
      v[k] = number(t[k], name, lineno, std::string("column ") + col[k]);
    // A line of 3 numbers has no t[3]: its messages name the default.
    const std::string d_text = t.size() == 4 ? t[3] : std::string("1 (the default)");
    if (!(v[3] > 0)) fail(name, lineno, "diameter d = " + d_text + " must be positive");
    if (!(v[3] >= kMinDiameter_d_L))
      fail(name, lineno,
           "diameter d = " + d_text + " is too small: at least " + shortest(kMinDiameter_d_L) +
               " d_L");
    // Diameters are in units of d_L (about 1); a sphere wider than the box overlaps its own
    // periodic images, and a huge one makes the neighbour search visit the whole image lattice.
    if (v[3] > kMaxDiameter)
      fail(name, lineno,
           "diameter d = " + d_text + " is too large: at most " + shortest(kMaxDiameter) + " d_L");
    const double min_side = std::min({bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L});
    if (!(v[3] < min_side))
      fail(name, lineno,
           "diameter d = " + d_text + " does not fit the box: need d < the smallest box side " +
               shortest(min_side));
    // Wrapping makes any coordinate a position in the box, but one far outside it (1e300) is a
    // unit or format error, not a periodic image: accept one box length beyond the box (z in
    // either convention, [0, Lz) or [-Lz, 0)).
    {
      const double Lb[3] = {bed.box.Lx_d_L, bed.box.Ly_d_L, bed.box.Lz_d_L};
      const double lo[3] = {-Lb[0], -Lb[1], -2 * Lb[2]};
      const double hi[3] = {2 * Lb[0], 2 * Lb[1], 2 * Lb[2]};
      for (int a = 0; a < 3; ++a)
        if (const std::string w = coordinate_problem(col[a], v[a], lo[a], hi[a]); !w.empty())
          fail(name, lineno, w + " (up to one box length beyond the box)");
    }
    src.lines.push_back(lineno);
    bed.x.push_back(into(v[0], bed.box.Lx_d_L, 0.0));
    bed.y.push_back(into(v[1], bed.box.Ly_d_L, 0.0));
    bed.z.push_back(into(v[2], bed.box.Lz_d_L, -bed.box.Lz_d_L));
    bed.d.push_back(v[3]);
  }
  if (in.bad()) fail(name, 0, "read error");
  if (!have_box) fail(name, 0, "no 'box Lx Ly Lz' line");
  if (bed.x.empty()) fail(name, 0, "no spheres");
  {
    // Two spheres at one centre make a contact without a normal direction.
    std::vector<std::size_t> order(bed.x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    auto key = [&](std::size_t i) { return std::array<double, 3>{bed.x[i], bed.y[i], bed.z[i]}; };
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
    for (std::size_t k = 1; k < order.size(); ++k)
      if (key(order[k]) == key(order[k - 1]))
        fail(name, 0,
             "spheres " + std::to_string(std::min(order[k], order[k - 1]) + 1) + " and " +
                 std::to_string(std::max(order[k], order[k - 1]) + 1) +
                 " (in file order) have the same centre: coincident spheres are not a bed");
  }
  bed.origin = "import:" + name;
  check_bed(bed, src, check);
  bed.id = bed_content_id(bed);
  return bed;
}

Bed read_bed_text(const std::string& path, const BedCheck& check) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open bed file '" + path + "'");
  return read_bed_text_stream(in, path, check);
}

std::string bed_text(const Bed& bed) {
  const std::size_t n = bed.size();
  if (bed.y.size() != n || bed.z.size() != n || bed.d.size() != n)
    throw InputError("write_bed_text: x, y, z and d have different lengths");
  std::ostringstream os;
  os << "# rodperc bed: " << n << " spheres, id " << bed.id << ", origin " << bed.origin << "\n"
     << "# lengths in d_L; periodic in x, y, z; columns x y z d\n"
     << "box " << shortest(bed.box.Lx_d_L) << ' ' << shortest(bed.box.Ly_d_L) << ' '
     << shortest(bed.box.Lz_d_L) << '\n';
  for (std::size_t i = 0; i < n; ++i)
    os << shortest(bed.x[i]) << ' ' << shortest(bed.y[i]) << ' ' << shortest(bed.z[i]) << ' '
       << shortest(bed.d[i]) << '\n';
  return os.str();
}

void write_bed_text(const Bed& bed, const OutputRequest& out) {
  write_output_text(out, bed_text(bed));
}

void write_bed_text(const Bed& bed, const std::string& path) {
  write_bed_text(bed, OutputRequest{path, "write_bed_text", "", true, {}, {}});
}

}  // namespace rodperc
