// Text beds (read_bed_text_stream): bad input must be an InputError; an accepted bed has its
// centres in the bed convention (x in [0, Lx), y in [0, Ly), z in [-Lz, 0)) and one diameter
// per centre, as the header promises and the neighbour grid assumes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>

#include "bed/bed_text_io.hpp"
#include "fuzz_reader.hpp"

namespace {

std::string coordinates(const rodperc::Bed& bed, std::size_t i) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "x y z d = %.17g %.17g %.17g %.17g in box %.17g %.17g %.17g",
                bed.x[i], bed.y[i], bed.z[i], bed.d[i], bed.box.Lx_d_L, bed.box.Ly_d_L,
                bed.box.Lz_d_L);
  return buf;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rodperc;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  Bed bed;
  if (!fuzz::accepts([&] { bed = read_bed_text_stream(in, "<fuzz>"); })) return 0;
  const std::size_t n = bed.size();
  if (n == 0 || bed.y.size() != n || bed.z.size() != n || bed.d.size() != n)
    fuzz::finding("an accepted bed has columns of different lengths or no sphere");
  const PeriodicBox& b = bed.box;
  for (std::size_t i = 0; i < n; ++i)
    if (!(bed.x[i] >= 0 && bed.x[i] < b.Lx_d_L && bed.y[i] >= 0 && bed.y[i] < b.Ly_d_L &&
          bed.z[i] >= -b.Lz_d_L && bed.z[i] < 0 && bed.d[i] > 0))
      fuzz::finding("sphere " + std::to_string(i + 1) +
                    " of an accepted bed is outside the box: " + coordinates(bed, i));
  return 0;
}
