#pragma once
// The paper's bed protocol (docs/physics.md section 5): random start, affine compression to
// phi_max, relaxation, slow decompression to phi_final, relaxation with background drag,
// freeze. Deterministic: the same protocol, seed and material give a bit-identical bed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bed/bed.hpp"
#include "core/units.hpp"

namespace rodperc {

// One stage of the build, as it ended.
struct BedStageLog {
  std::string name;  // "compress", "relax_max", "decompress", "relax_final"
  long steps = 0;
  double phi = 0;         // packing fraction at the end of the stage
  double e_kin = 0;       // [m_L g d_L]
  double e_pot = 0;       // elastic energy of the overlaps [m_L g d_L]
  bool converged = true;  // relaxations: stopping criterion met before max_relax_steps
  // Relaxations stop when e_kin < ratio * e_pot, or, once e_pot <= ratio * e_ref, when
  // e_kin < ratio * e_ref. e_ref: n_bed m_L g d_L for relax_max; for relax_final the elastic
  // energy of the relaxed jammed bed at phi_max (n_bed m_L g d_L if it was not jammed).
  double e_ref = 0;
};

struct BedBuildLog {
  std::vector<BedStageLog> stages;
  double dt_T = 0, dt_s = 0;   // bed time step
  double gamma_b_reduced = 0;  // background drag [m_L / T]
  long neighbour_rebuilds = 0;
  double e_kin_final = 0, e_pot_final = 0;
  double ke_pe_ratio_final = 0;  // e_kin / e_pot (infinity when e_pot == 0)
  long total_steps() const;
};

// Throws InputError naming the offending value and its valid range.
void validate_bed_protocol(const BedProtocol& p);

// Told every 1000 steps of the build where it is (a stage name of BedStageLog, the packing
// fraction, the steps of the stage so far); it decides itself how often to report. A 3000-sphere
// bed takes about a minute: a batch job's log would otherwise be silent.
using BedProgress = std::function<void(const char* stage, double phi, long steps)>;

// Builds the bed (positions in d_L, d = 1, origin "protocol", id = bed_protocol_id).
Bed build_bed(const BedProtocol& p, const Material& mat, BedBuildLog* log = nullptr,
              const BedProgress& progress = {});

// Paper defaults with the given seed and number of spheres.
Bed make_bed_for_seed(std::uint64_t seed, int n_bed, const Material& mat);

// 16 hex digits identifying the protocol, seed and material (and the algorithm version).
std::string bed_protocol_id(const BedProtocol& p, const Material& mat);

// FNV-1a 64 over a canonical little-endian byte stream, for stable identifiers of beds.
class StableHash {
 public:
  void add_bytes(const void* data, std::size_t n);
  void add_u64(std::uint64_t v);
  void add_double(double v);  // bit pattern, with -0.0 folded onto +0.0
  void add_string(const std::string& s);
  std::uint64_t value() const { return h_; }
  std::string hex() const;  // 16 lower-case hex digits

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace rodperc
