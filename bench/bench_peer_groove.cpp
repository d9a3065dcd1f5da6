// rodperc's half of the LAMMPS friction check (bench/peers/lammps/friction_check.py): one rod
// started at rest among fixed bed spheres read from a file, integrated with friction mu.
//
//   bench_peer_groove --geom FILE --mu MU --steps N [--R 7] [--A 11] [--n 11]
//
// FILE (d_L units, written by friction_check.py): a line "box Lx Ly Lz", a line
// "rod rx ry rz ux uy uz" and one line "bed x y z d" per sphere. Default material, the rod
// geometry RodGeometry::from_A(R, A, n). Prints "slide_d_L X": the displacement of the centre
// along the initial axis after N steps.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "dem/bed_image_grid.hpp"
#include "dem/rod_integrator.hpp"
#include "geometry/rod_geometry.hpp"

using namespace rodperc;

int main(int argc, char** argv) {
  std::string geom;
  double mu = 0, R = 7, A = 11;
  int n = 11;
  long steps = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--geom")
      geom = v;
    else if (k == "--mu")
      mu = std::atof(v.c_str());
    else if (k == "--steps")
      steps = std::atol(v.c_str());
    else if (k == "--R")
      R = std::atof(v.c_str());
    else if (k == "--A")
      A = std::atof(v.c_str());
    else if (k == "--n")
      n = std::atoi(v.c_str());
  }
  std::ifstream f(geom);
  if (!f || steps <= 0) {
    std::fprintf(stderr, "usage: bench_peer_groove --geom FILE --mu MU --steps N (see its head)\n");
    return 2;
  }
  Bed bed;
  RodState s0;
  for (std::string line; std::getline(f, line);) {
    std::istringstream is(line);
    std::string what;
    is >> what;
    if (what == "box") {
      is >> bed.box.Lx_d_L >> bed.box.Ly_d_L >> bed.box.Lz_d_L;
    } else if (what == "rod") {
      is >> s0.r[0] >> s0.r[1] >> s0.r[2] >> s0.u[0] >> s0.u[1] >> s0.u[2];
      // Into rodperc's box (z in [-Lz, 0), no image above the top face); the box line comes first.
      s0.r[0] = bed.box.wrap_x(s0.r[0]);
      s0.r[1] = bed.box.wrap_y(s0.r[1]);
      s0.r[2] = bed.box.wrap_z(s0.r[2]);
    } else if (what == "bed") {
      double x, y, z, d;
      is >> x >> y >> z >> d;
      bed.x.push_back(bed.box.wrap_x(x));
      bed.y.push_back(bed.box.wrap_y(y));
      bed.z.push_back(bed.box.wrap_z(z));
      bed.d.push_back(d);
    }
  }
  bed.id = "peer-groove";
  const Material mat;
  const RodGeometry g = RodGeometry::from_A(R, A, n, mat);
  const BedImageGrid grid(bed);
  RodIntegrator integ(grid, g, make_dynamics(g, mat, false, 0.08, 0.5, mu));
  integ.reset(s0);
  for (long i = 0; i < steps; ++i)
    if (!integ.step()) {
      std::fprintf(stderr, "bench_peer_groove: step %ld failed\n", i);
      return 1;
    }
  double slide = 0;
  for (int c = 0; c < 3; ++c) slide += (integ.state().r[c] - s0.r[c]) * s0.u[c];
  std::printf("slide_d_L %.9g\n", slide);
  return 0;
}
