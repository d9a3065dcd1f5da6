#pragma once
// A frozen bed of spheres (docs/physics.md section 5), lengths in d_L. Positions are wrapped into
// the box: x in [0, Lx), y in [0, Ly), z in [-Lz, 0). Diameters default to 1 (monodisperse);
// a polydisperse bed is the same struct with other d values.
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/periodic_box.hpp"

namespace rodperc {

// How a bed was made, recorded with it. Defaults are the paper's.
struct BedProtocol {
  std::uint64_t seed = 1;
  int n_bed = 3000;
  double phi_initial = 0.1;
  double aspect_x = 20, aspect_y = 20, aspect_z = 36;  // initial box ratios
  double strain_compress = 1e-3;                       // per step
  double phi_max = 0.65;
  double strain_decompress = 2e-4;  // per step
  double phi_final = 0.60;
  double dt_fraction = 1.0 / 50.0;  // of t_c(large-large)
  double gamma_b_fraction = 0.1;    // background drag gamma_b = fraction * gamma_n
  bool affine = true;               // false: boundary-only scaling (positions not moved)
  double relax_ke_pe_ratio = 1e-4;  // stop relaxing when E_kin / E_pot (or E_kin) is below this
  int max_relax_steps = 200000;     // per relaxation stage
};

struct Bed {
  PeriodicBox box;
  std::vector<double> x, y, z, d;  // centres and diameters [d_L]
  std::string id;                  // stable identifier (hash of protocol or of the imported data)
  std::string origin;              // "protocol" or "import:<file>"
  BedProtocol protocol;            // meaningful when origin == "protocol"

  std::size_t size() const { return x.size(); }
  double max_diameter() const;
  double packing_fraction() const;
};

}  // namespace rodperc
