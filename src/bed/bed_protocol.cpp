#include "bed/bed_protocol.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "bed/bed_parameters.hpp"
#include "core/error.hpp"
#include "core/random.hpp"

namespace rodperc {

// ---------------------------------------------------------------------------------------------
// Stable hash.

void StableHash::add_bytes(const void* data, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h_ ^= b[i];
    h_ *= 0x100000001b3ULL;
  }
}

void StableHash::add_u64(std::uint64_t v) {
  unsigned char b[8];  // explicit little-endian, so the id does not depend on the host
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
  add_bytes(b, 8);
}

void StableHash::add_double(double v) { add_u64(std::bit_cast<std::uint64_t>(v == 0.0 ? 0.0 : v)); }

void StableHash::add_string(const std::string& s) {
  add_u64(s.size());  // length prefix: "ab"+"c" and "a"+"bc" differ
  add_bytes(s.data(), s.size());
}

std::string StableHash::hex() const {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 0; i < 16; ++i) s[15 - i] = digits[(h_ >> (4 * i)) & 0xf];
  return s;
}

long BedBuildLog::total_steps() const {
  long n = 0;
  for (const auto& s : stages) n += s.steps;
  return n;
}

namespace {

constexpr double kSphereVolume = std::numbers::pi / 6.0;  // unit sphere (d = d_L)
constexpr double kSkin = 0.1;  // neighbour-list skin [d_L]: rebuilds every few hundred steps
// The smallest box side must exceed twice the list range, so that one image is enough.
constexpr double kMinSide = 2.0 * (1.0 + kSkin);

using Vec3 = std::array<double, 3>;

Vec3 box_for_phi(const BedProtocol& p, double phi) {
  const double c =
      std::cbrt(p.n_bed * kSphereVolume / phi / (p.aspect_x * p.aspect_y * p.aspect_z));
  return {p.aspect_x * c, p.aspect_y * c, p.aspect_z * c};
}

[[noreturn]] void refuse(const std::string& name, double value, const std::string& range) {
  std::ostringstream os;
  os.precision(17);
  os << "bed." << name << " = " << value << " is invalid: need " << range;
  throw InputError(os.str());
}

// Frictionless spheres of unit diameter and mass in a periodic box centred on the origin
// (x in [-L/2, L/2)), linear spring-dashpot contacts, background drag, velocity Verlet.
// Spheres are kept in cell order (re-sorted at every list rebuild) so that neighbours sit
// close in memory; id maps a slot back to the sphere's original index. Padded 4-vectors
// let the integration loops vectorise without store-forwarding stalls.
class BedSim {
 public:
  struct alignas(32) V4 {
    double x, y, z, w;
  };

  BedSim(Vec3 box, double k, double gn, double gb, double dt, bool affine)
      : L(box), k_(k), gn_(gn), gb_(gb), dt_(dt), affine_(affine) {}

  std::vector<V4> r, v, f;  // positions, velocities, forces (= accelerations, m = 1)
  std::vector<int> id;
  Vec3 L;
  double e_kin = 0, e_pot = 0;
  long rebuilds = 0;

  std::size_t size() const { return r.size(); }
  double phi() const { return static_cast<double>(size()) * kSphereVolume / (L[0] * L[1] * L[2]); }

  // At rest at the given centred positions.
  void start(const std::vector<Vec3>& pos) {
    const std::size_t n = pos.size();
    r.resize(n), v.assign(n, V4{0, 0, 0, 0}), f.assign(n, V4{0, 0, 0, 0}), id.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      r[i] = V4{pos[i][0], pos[i][1], pos[i][2], 0};
      id[i] = static_cast<int>(i);
    }
    rebuild();
    add_contact_forces();  // onto f = 0: at rest, no drag
  }

  // One velocity-Verlet step; when new_box is given the box (and, if affine, every position
  // relative to the centre) is rescaled to it after the position update, before the forces.
  // Velocity-dependent forces (dashpot, drag) use the half-step velocity.
  void step(const Vec3* new_box) {
    const double h = 0.5 * dt_, dt = dt_, gb = gb_;
    const std::size_t n = size();
    V4* __restrict rp = r.data();
    V4* __restrict vp = v.data();
    V4* __restrict fp = f.data();
    for (std::size_t i = 0; i < n; ++i) {
      vp[i].x += h * fp[i].x, vp[i].y += h * fp[i].y, vp[i].z += h * fp[i].z,
          vp[i].w += h * fp[i].w;
      rp[i].x += dt * vp[i].x, rp[i].y += dt * vp[i].y, rp[i].z += dt * vp[i].z,
          rp[i].w += dt * vp[i].w;
      // The next forces start from the background drag; the contacts add on.
      fp[i].x = -gb * vp[i].x, fp[i].y = -gb * vp[i].y, fp[i].z = -gb * vp[i].z,
      fp[i].w = -gb * vp[i].w;
    }
    if (new_box) rescale(*new_box);
    if (list_stale()) rebuild();
    add_contact_forces();
    double ek = 0;
    for (std::size_t i = 0; i < n; ++i) {
      V4& q = v[i];
      q.x += h * f[i].x, q.y += h * f[i].y, q.z += h * f[i].z;
      ek += q.x * q.x + q.y * q.y + q.z * q.z;
    }
    e_kin = 0.5 * ek;
  }

 private:
  double k_, gn_, gb_, dt_;
  bool affine_;
  // Verlet list: pairs i < j within 1 + skin at the last rebuild, each with its periodic image
  // n in {-1,0,1}^3 (code 0..26). Positions are wrapped only at rebuilds, so n stays right
  // until the next one; the shift is n * L with the current box.
  std::vector<int> pi_, pj_;
  std::vector<unsigned char> code_;
  std::vector<V4> ref_;  // positions at the last rebuild
  Vec3 L0_{}, F_{};      // box at the last rebuild; position scale factor since then
  // Scratch, kept to avoid reallocating.
  std::vector<int> cell_, head_, order_, fill_;
  std::vector<V4> r2_, v2_, f2_;
  std::vector<int> id2_, cell2_;

  void rescale(const Vec3& nb) {
    const Vec3 s = {nb[0] / L[0], nb[1] / L[1], nb[2] / L[2]};
    L = nb;
    if (!affine_) return;
    for (int a = 0; a < 3; ++a) F_[a] *= s[a];
    for (V4& p : r) p.x *= s[0], p.y *= s[1], p.z *= s[2];
  }

  // A pair absent from the list was >= 1 + skin apart at the rebuild. Since then its distance
  // shrank by at most the position scaling, twice the largest non-affine displacement, and
  // (boundary-only scaling) the change of the image shift. The list is good while that bound
  // stays above the contact distance 1.
  bool list_stale() const {
    double md2 = 0;
    const std::size_t n = size();
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = r[i].x - F_[0] * ref_[i].x, dy = r[i].y - F_[1] * ref_[i].y,
                   dz = r[i].z - F_[2] * ref_[i].z;
      const double d2 = dx * dx + dy * dy + dz * dz;
      md2 = d2 > md2 ? d2 : md2;
    }
    double s2 = 0;
    for (int a = 0; a < 3; ++a) s2 += (L[a] - F_[a] * L0_[a]) * (L[a] - F_[a] * L0_[a]);
    const double fmin = std::min({F_[0], F_[1], F_[2]});
    return fmin * (1.0 + kSkin) - 2.0 * std::sqrt(md2) - std::sqrt(s2) < 1.0;
  }

  static double wrap_centred(double x, double len) {
    if (x >= -0.5 * len && x < 0.5 * len) return x;
    const double w = x - len * std::floor(x / len + 0.5);
    return (w >= 0.5 * len) ? w - len : ((w < -0.5 * len) ? w + len : w);
  }

  // Adds (i, j) with its minimum image if closer than rl2 (positions freshly wrapped).
  void try_pair(std::size_t i, std::size_t j, double rl2) {
    const double* a = &r[i].x;
    const double* b = &r[j].x;
    double d2 = 0;
    int code = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = a[k] - b[k];
      const int m = d >= 0.5 * L[k] ? -1 : (d < -0.5 * L[k] ? 1 : 0);
      const double dm = d + m * L[k];
      d2 += dm * dm;
      code = 3 * code + (m + 1);
    }
    if (d2 >= rl2) return;
    pi_.push_back(static_cast<int>(i)), pj_.push_back(static_cast<int>(j));
    code_.push_back(static_cast<unsigned char>(code));
  }

  void rebuild() {
    ++rebuilds;
    const std::size_t n = size();
    for (V4& p : r)
      p.x = wrap_centred(p.x, L[0]), p.y = wrap_centred(p.y, L[1]), p.z = wrap_centred(p.z, L[2]);
    const double rl = 1.0 + kSkin, rl2 = rl * rl;
    int nc[3];
    for (int a = 0; a < 3; ++a) nc[a] = static_cast<int>(L[a] / rl);
    pi_.clear(), pj_.clear(), code_.clear();
    if (nc[0] < 3 || nc[1] < 3 || nc[2] < 3) {  // small box: all pairs
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) try_pair(i, j, rl2);
    } else {
      // Linked cells of side >= 1 + skin: the 27 cells around a sphere hold all its neighbours.
      const int ncell = nc[0] * nc[1] * nc[2];
      cell_.resize(n), order_.resize(n), head_.assign(ncell + 1, 0);
      auto cidx = [&](double x, int a) {
        return std::clamp(static_cast<int>((x / L[a] + 0.5) * nc[a]), 0, nc[a] - 1);
      };
      for (std::size_t i = 0; i < n; ++i) {
        cell_[i] = (cidx(r[i].x, 0) * nc[1] + cidx(r[i].y, 1)) * nc[2] + cidx(r[i].z, 2);
        ++head_[cell_[i] + 1];
      }
      for (int c = 0; c < ncell; ++c) head_[c + 1] += head_[c];
      fill_.assign(head_.begin(), head_.end() - 1);
      for (std::size_t i = 0; i < n; ++i) order_[fill_[cell_[i]]++] = static_cast<int>(i);
      // Reorder the spheres by cell (a stable counting sort: deterministic).
      r2_.resize(n), v2_.resize(n), f2_.resize(n), id2_.resize(n), cell2_.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        const auto o = static_cast<std::size_t>(order_[k]);
        r2_[k] = r[o], v2_[k] = v[o], f2_[k] = f[o], id2_[k] = id[o], cell2_[k] = cell_[o];
      }
      r.swap(r2_), v.swap(v2_), f.swap(f2_), id.swap(id2_);
      auto wrapc = [&](int c, int a) { return c < 0 ? c + nc[a] : (c >= nc[a] ? c - nc[a] : c); };
      for (std::size_t i = 0; i < n; ++i) {
        const int c = cell2_[i];
        const int cx = c / (nc[1] * nc[2]), cy = (c / nc[2]) % nc[1], cz = c % nc[2];
        for (int ox = -1; ox <= 1; ++ox)
          for (int oy = -1; oy <= 1; ++oy) {
            const int base = (wrapc(cx + ox, 0) * nc[1] + wrapc(cy + oy, 1)) * nc[2];
            for (int oz = -1; oz <= 1; ++oz) {
              const int c2 = base + wrapc(cz + oz, 2);
              for (int j = std::max(head_[c2], static_cast<int>(i) + 1); j < head_[c2 + 1]; ++j)
                try_pair(i, static_cast<std::size_t>(j), rl2);
            }
          }
      }
    }
    ref_ = r;
    L0_ = L;
    F_ = {1.0, 1.0, 1.0};
  }

  // One sweep of the list, grouped by i (the list is built i by i) so that i's force sums
  // in registers. (Measured: faster here than splitting into branch-free passes.)
  void add_contact_forces() {
    const std::size_t np = pi_.size();
    V4 shift[27];
    for (int c = 0; c < 27; ++c)
      shift[c] = V4{(c / 9 - 1) * L[0], (c / 3 % 3 - 1) * L[1], (c % 3 - 1) * L[2], 0};
    double ep = 0;
    for (std::size_t p = 0; p < np;) {
      const auto i = static_cast<std::size_t>(pi_[p]);
      const V4 ri = r[i], vi = v[i];
      double fxi = 0, fyi = 0, fzi = 0;
      for (; p < np && static_cast<std::size_t>(pi_[p]) == i; ++p) {
        const auto j = static_cast<std::size_t>(pj_[p]);
        const V4& sh = shift[code_[p]];
        const double dx = ri.x - r[j].x + sh.x, dy = ri.y - r[j].y + sh.y,
                     dz = ri.z - r[j].z + sh.z;
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 >= 1.0) continue;
        // Overlap alpha = 1 - |d|, n = d/|d| (j -> i), alpha_dot = -(v_i - v_j).n, force on i
        // (k alpha + gamma alpha_dot) n = s d with s = (k alpha |d| - gamma (v_i - v_j).d) / d^2.
        // (1/d^2 rather than 1/|d|: the division need not wait for the square root.)
        const double d = std::sqrt(d2), inv2 = 1.0 / d2, alpha = 1.0 - d;
        const double dv = (vi.x - v[j].x) * dx + (vi.y - v[j].y) * dy + (vi.z - v[j].z) * dz;
        const double s = k_ * alpha * d * inv2 - gn_ * dv * inv2;
        fxi += s * dx, fyi += s * dy, fzi += s * dz;
        f[j].x -= s * dx, f[j].y -= s * dy, f[j].z -= s * dz;
        ep += alpha * alpha;
      }
      f[i].x += fxi, f[i].y += fyi, f[i].z += fzi;
    }
    e_pot = 0.5 * k_ * ep;
  }
};

// Random sequential placement of non-overlapping unit spheres in the centred box.
std::vector<Vec3> place_random(const Vec3& L, int n, std::uint64_t seed) {
  RandomStream rng(seed, StreamKind::Bed, 0);
  std::vector<Vec3> pos;
  pos.reserve(static_cast<std::size_t>(n));
  int nc[3];
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(L[a]));  // cells >= 1
  const bool use_cells = nc[0] >= 3 && nc[1] >= 3 && nc[2] >= 3;
  std::vector<int> head(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2], -1), next;
  auto cidx = [&](double v, int a) {
    return std::clamp(static_cast<int>((v / L[a] + 0.5) * nc[a]), 0, nc[a] - 1);
  };
  auto overlaps = [&](const Vec3& p, std::size_t j) {
    double r2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double d = PeriodicBox::min_image(p[a] - pos[j][a], L[a]);
      r2 += d * d;
    }
    return r2 < 1.0;
  };
  const long max_tries = 1000000;
  for (int i = 0; i < n; ++i) {
    for (long tries = 1;; ++tries) {
      if (tries > max_tries)
        throw RuntimeFailure("bed protocol: random placement failed at sphere " +
                             std::to_string(i) + "; lower phi_initial");
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = (rng.uniform() - 0.5) * L[a];
      bool bad = false;
      if (use_cells) {
        const int cx = cidx(p[0], 0), cy = cidx(p[1], 1), cz = cidx(p[2], 2);
        for (int ox = -1; ox <= 1 && !bad; ++ox)
          for (int oy = -1; oy <= 1 && !bad; ++oy)
            for (int oz = -1; oz <= 1 && !bad; ++oz) {
              const int c =
                  (((cx + ox + nc[0]) % nc[0]) * nc[1] + (cy + oy + nc[1]) % nc[1]) * nc[2] +
                  (cz + oz + nc[2]) % nc[2];
              for (int j = head[c]; j >= 0 && !bad; j = next[j]) bad = overlaps(p, j);
            }
      } else {
        for (std::size_t j = 0; j < pos.size() && !bad; ++j) bad = overlaps(p, j);
      }
      if (bad) continue;
      pos.push_back(p);
      if (use_cells) {
        const int c = (cidx(p[0], 0) * nc[1] + cidx(p[1], 1)) * nc[2] + cidx(p[2], 2);
        next.push_back(head[c]);
        head[c] = i;
      }
      break;
    }
  }
  return pos;
}

// Relaxed: kinetic energy negligible against the elastic energy (the paper's
// E_kin / E_pot < ratio), or, once the overlaps have (nearly) gone and that ratio means
// nothing, against a reference energy: E_pot <= ratio e_ref and E_kin < ratio e_ref.
enum class Relaxed { no, by_ratio, by_ref };
Relaxed relaxed(const BedSim& s, double ratio, double e_ref) {
  if (s.e_kin < ratio * s.e_pot) return Relaxed::by_ratio;
  if (s.e_pot <= ratio * e_ref && s.e_kin < ratio * e_ref) return Relaxed::by_ref;
  return Relaxed::no;
}

}  // namespace

void validate_bed_protocol(const BedProtocol& p) {
  check_ranges(p, bed_parameters(), "bed.");
  // The ends the table gives as other parameters.
  if (!(p.phi_max > p.phi_initial))
    refuse("phi_max", p.phi_max,
           "phi_initial = " + param_number_text(p.phi_initial) + " < phi_max < 0.74");
  if (!(p.phi_final <= p.phi_max))
    refuse("phi_final", p.phi_final, "0 < phi_final <= phi_max = " + param_number_text(p.phi_max));
  const Vec3 b = box_for_phi(p, p.phi_max);
  const double side = std::min({b[0], b[1], b[2]});
  if (side <= kMinSide) {
    std::ostringstream os;
    os << "bed.n_bed = " << p.n_bed << " is invalid: need a smallest box side above " << kMinSide
       << " d_L at phi_max, it gives " << side << " d_L (raise n_bed)";
    throw InputError(os.str());
  }
}

std::string bed_protocol_id(const BedProtocol& p, const Material& mat) {
  StableHash h;
  // Bump the tag whenever the algorithm changes the bed bits (integrator, list skin, order).
  h.add_string("rodperc-bed-protocol-v1");
  h.add_u64(p.seed);
  h.add_u64(static_cast<std::uint64_t>(p.n_bed));
  for (double v :
       {p.phi_initial, p.aspect_x, p.aspect_y, p.aspect_z, p.strain_compress, p.phi_max,
        p.strain_decompress, p.phi_final, p.dt_fraction, p.gamma_b_fraction, p.relax_ke_pe_ratio})
    h.add_double(v);
  h.add_u64(p.affine ? 1 : 0);
  h.add_u64(static_cast<std::uint64_t>(p.max_relax_steps));
  for (double v : {mat.d_L_cm, mat.rho_g_cm3, mat.k_n_dyn_cm, mat.gamma_n_g_s, mat.g_cm_s2})
    h.add_double(v);
  return h.hex();
}

Bed build_bed(const BedProtocol& p, const Material& mat, BedBuildLog* log,
              const BedProgress& progress) {
  validate_bed_protocol(p);
  const ContactTiming ct = contact_timing(0.5 * mat.m_L_g(), mat);  // throws if overdamped
  const double dt_s = ct.t_c_s * p.dt_fraction;
  const double dt = dt_s / mat.T_s();
  const double gn = mat.gamma_n_reduced();
  const double gb = p.gamma_b_fraction * gn;

  BedSim s(box_for_phi(p, p.phi_initial), mat.k_n_reduced(), gn, gb, dt, p.affine);
  s.start(place_random(s.L, p.n_bed, p.seed));

  BedBuildLog lg;
  lg.dt_T = dt, lg.dt_s = dt_s, lg.gamma_b_reduced = gb;
  auto record = [&](const char* name, long steps, bool conv) {
    lg.stages.push_back({name, steps, s.phi(), s.e_kin, s.e_pot, conv});
  };

  // Scale the box by (1 +- strain) per step; the last step is partial and lands exactly on
  // the target box, so phi reaches its target to round-off.
  auto tell = [&](const char* stage, long steps) {
    if (progress && steps % 1000 == 0) progress(stage, s.phi(), steps);
  };
  auto scale_to = [&](const char* stage, double phi_target, double factor, bool grow) {
    const Vec3 target = box_for_phi(p, phi_target);
    long steps = 0;
    for (;;) {
      tell(stage, steps);
      Vec3 nb = {s.L[0] * factor, s.L[1] * factor, s.L[2] * factor};
      const bool last = grow ? nb[0] * nb[1] * nb[2] >= target[0] * target[1] * target[2]
                             : nb[0] * nb[1] * nb[2] <= target[0] * target[1] * target[2];
      if (last) nb = target;
      s.step(&nb);
      ++steps;
      if (last) return steps;
    }
  };
  auto relax = [&](const char* name, double e_ref) {
    long steps = 0;
    Relaxed how;
    while ((how = relaxed(s, p.relax_ke_pe_ratio, e_ref)) == Relaxed::no &&
           steps < p.max_relax_steps) {
      tell(name, steps);
      s.step(nullptr);
      ++steps;
    }
    record(name, steps, how != Relaxed::no);
    lg.stages.back().e_ref = e_ref;
    return how;
  };

  record("compress", scale_to("compress", p.phi_max, 1.0 - p.strain_compress, false), true);
  // Energy scale where E_pot ~ 0 (an unjammed bed): one m_L g d_L per sphere.
  const double e_unit = static_cast<double>(p.n_bed);
  const Relaxed how = relax("relax_max", e_unit);
  // The final relaxation, where E_pot goes to zero, stops at the kinetic energy that counted
  // as negligible at phi_max: ratio times the elastic energy of the relaxed jammed bed (what
  // the decompression releases); the per-sphere scale if phi_max was not jammed.
  const double e_ref = (how == Relaxed::by_ratio && s.e_pot > 0) ? s.e_pot : e_unit;
  long nd = 0;
  if (p.phi_final < p.phi_max)
    nd = scale_to("decompress", p.phi_final, 1.0 + p.strain_decompress, true);
  record("decompress", nd, true);
  relax("relax_final", e_ref);

  lg.neighbour_rebuilds = s.rebuilds;
  lg.e_kin_final = s.e_kin, lg.e_pot_final = s.e_pot;
  lg.ke_pe_ratio_final = s.e_pot > 0 ? s.e_kin / s.e_pot : std::numeric_limits<double>::infinity();
  if (log) *log = lg;

  for (const auto& q : s.r)
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)))
      throw RuntimeFailure(
          "bed protocol: the simulation diverged (non-finite positions); "
          "lower dt_fraction or the strain per step");

  Bed bed;
  bed.box = {s.L[0], s.L[1], s.L[2]};
  const std::size_t n = s.size();
  bed.x.resize(n), bed.y.resize(n), bed.z.resize(n), bed.d.assign(n, 1.0);
  // Centred coordinates -> x in [0, Lx), y in [0, Ly), z in [-Lz, 0).
  for (std::size_t k = 0; k < n; ++k) {
    const auto& q = s.r[k];
    double xo = q.x + 0.5 * s.L[0], yo = q.y + 0.5 * s.L[1], zo = q.z - 0.5 * s.L[2];
    if (!(xo >= 0 && xo < s.L[0])) xo = bed.box.wrap_x(xo);
    if (!(yo >= 0 && yo < s.L[1])) yo = bed.box.wrap_y(yo);
    if (!(zo >= -s.L[2] && zo < 0)) zo = bed.box.wrap_z(zo);
    const auto i = static_cast<std::size_t>(s.id[k]);  // original placement order
    bed.x[i] = xo, bed.y[i] = yo, bed.z[i] = zo;
  }
  bed.origin = "protocol";
  bed.protocol = p;
  bed.id = bed_protocol_id(p, mat);
  return bed;
}

Bed make_bed_for_seed(std::uint64_t seed, int n_bed, const Material& mat) {
  BedProtocol p;
  p.seed = seed;
  p.n_bed = n_bed;
  return build_bed(p, mat);
}

}  // namespace rodperc
