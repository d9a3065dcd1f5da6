#pragma once
// One rod against a frozen bed: contact forces and the symplectic step (docs/physics.md sections 3,
// 4). The hot loop works on plain arrays (the rod's CandidateList) and allocates nothing: the
// candidate vectors keep their capacity between rebuilds.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/bed_image_grid.hpp"
#include "dem/contact_law.hpp"
#include "dem/rod_state.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {

struct DynamicsParams {
  LinearSpringDashpot law;
  // mu = 0 (the default): frictionless, the axis-perpendicular rotation of docs/physics.md
  // section 4. mu > 0: the tangential law and the full rigid-body rotation of sections 3.1, 4.1.
  TangentialSpringDashpot tangential;
  double gravity = 1.0;  // in units of g (1 in a real run; 0 for isolated collision tests)
  double dt_T = 0;
  double skin_d_L = 0.08;
  double max_overlap_d_L = 0;    // runaway overlap: the step reports failure beyond it
  bool skip_free_flight = true;  // skip the contact search while no contact can begin
};

// mu > 0 turns friction on with k_t = kt_ratio k_n and gamma_t = gammat_ratio gamma_n.
DynamicsParams make_dynamics(const RodGeometry& geom, const Material& mat, bool clip_attractive,
                             double skin_d_L, double max_overlap_fraction, double mu = 0,
                             double kt_ratio = TangentialSpringDashpot::kDefaultKtRatio,
                             double gammat_ratio = TangentialSpringDashpot::kDefaultGammatRatio);

// A contact of constituent k with a candidate bed-sphere image.
struct Contact {
  int constituent;
  int candidate;  // slot in the candidate list (one image of one bed sphere)
  int sphere;     // bed sphere index
  double n[3];    // unit normal from the bed sphere centre to the constituent centre
  double alpha;   // overlap [d_L]
};

class RodIntegrator {
 public:
  RodIntegrator(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& p);

  // Sets the state, builds the candidate list and evaluates the forces at the new state.
  void reset(const RodState& s);

  // One velocity-Verlet step (MercuryDPM's order: half kick, drift and rotation, forces with
  // the half-step velocities, half kick). Returns false on a runaway overlap. While the rod is
  // provably in free flight (its clearance to every bed sphere exceeds the distance it can
  // travel) the contact search is skipped.
  // With friction (mu > 0) the same order with the full rigid-body rotation (section 4.1); the
  // branch is taken the same way for a whole task.
  bool step() {
    if (free_steps_ > 0) {
      if (friction_)
        free_step_friction();
      else
        free_step();
      return true;
    }
    return friction_ ? full_step_friction() : full_step();
  }

  // k free-flight steps in a row (k <= free_flight_steps_left()), adding each step's |v_z| to
  // `abs_vz_sum` in order (the trap detector's running bin sum).
  void free_run(std::int64_t k, double& abs_vz_sum) {
    if (friction_) {
      for (std::int64_t i = 0; i < k; ++i) {
        free_step_friction();
        abs_vz_sum += std::fabs(s_.v[2]);
      }
      return;
    }
    for (std::int64_t i = 0; i < k; ++i) {
      free_step();
      abs_vz_sum += std::fabs(s_.v[2]);
    }
  }

  const RodState& state() const { return s_; }
  const CandidateList& candidates() const { return cand_; }
  // Total force incl. gravity [m_L g] and torque about the centre [m_L g d_L].
  std::array<double, 3> force() const { return {F_[0], F_[1], F_[2] - M_ * p_.gravity}; }
  const double* torque() const { return T_; }
  int contacts() const { return contacts_; }  // constituent-sphere pairs in the last force call
  std::int64_t free_flight_steps_left() const { return free_steps_; }
  double max_overlap_d_L() const { return max_alpha_; }

  // Energies in m_L g d_L: for the energy-conservation check. With friction the kinetic energy
  // counts the spin about the axis (I_par) and the elastic energy the tangential springs.
  double kinetic_energy() const;
  double elastic_energy() const;

  bool friction() const { return friction_; }
  // Rotational kinetic energy [m_L g d_L]: I_perp |omega_perp|^2 / 2 + I_par omega_par^2 / 2.
  double rotational_energy() const {
    const double wp = s_.w[0] * s_.u[0] + s_.w[1] * s_.u[1] + s_.w[2] * s_.u[2];
    const double w2 = s_.w[0] * s_.w[0] + s_.w[1] * s_.w[1] + s_.w[2] * s_.w[2];
    return 0.5 * I_ * (w2 - wp * wp) + 0.5 * (friction_ ? I_par_ : I_) * wp * wp;
  }
  // Contacts at the Coulomb limit (sliding) in the last force call; 0 without friction.
  int sliding_contacts() const { return sliding_; }
  // Sum over the contacts of the last force call of the tangential contact force [m_L g].
  const double* tangential_force() const { return Ft_; }

  // Calls f(const Contact&) for every contact at the current state (not used in the step).
  template <class F>
  void for_each_contact(F&& f) const;

 private:
  friend class RodBlock;  // the SIMD path keeps this state per lane (src/dem/rod_block.hpp)
  bool full_step();
  // A step without contact forces: bitwise what full_step does when no contact exists (v_x,
  // v_y and omega are untouched, v_z feels gravity, u turns with the cached coefficients).
  void free_step() {
    --free_steps_;
    RodState& s = s_;
    s.v[2] -= half_g_dt_;
    for (int c = 0; c < 3; ++c) s.r[c] += p_.dt_T * s.v[c];
    if (rot_w2_ > 0.0) rotate_axis();
    s.v[2] -= half_g_dt_;
  }
  // u <- u cos a + (w x u) sin(a)/|w| (w perpendicular to u), renormalised.
  void rotate_axis() {
    RodState& s = s_;
    const double cx = s.w[1] * s.u[2] - s.w[2] * s.u[1];
    const double cy = s.w[2] * s.u[0] - s.w[0] * s.u[2];
    const double cz = s.w[0] * s.u[1] - s.w[1] * s.u[0];
    const double ux = s.u[0] * rot_c_ + cx * rot_s_;
    const double uy = s.u[1] * rot_c_ + cy * rot_s_;
    const double uz = s.u[2] * rot_c_ + cz * rot_s_;
    // One Newton step for 1/sqrt(|u|^2) near 1: error O((|u|^2 - 1)^2), below round-off.
    const double q = 0.5 * (3.0 - (ux * ux + uy * uy + uz * uz));
    s.u[0] = ux * q;
    s.u[1] = uy * q;
    s.u[2] = uz * q;
  }
  void rotation_coefficients(double w2, double& c, double& sa_over_w) const;
  // The candidate nearest to contact: smallest (capsule distance^2 - reach^2), at slot i.
  struct Nearest {
    double clear2 = 1e300;
    std::size_t i = 0;
  };
  // The one contact search of both laws: the capsule filter of every candidate slot, then the
  // overlap test of each constituent; on_contact(slot, k, s_k, n_x, n_y, n_z, alpha) for every
  // pair in contact, in slot then constituent order (n from the bed sphere to the constituent).
  template <class OnContact>
  Nearest scan_overlaps(OnContact&& on_contact) const;
  // Stores the force call's totals and plans the free flight when nothing touches.
  void finish_forces(const double F[3], const double T[3], int contacts, double max_alpha,
                     const Nearest& nearest);
  void compute_forces();

  // Friction (mu > 0): docs/physics.md sections 3.1 and 4.1.
  bool full_step_friction();
  void free_step_friction() {
    --free_steps_;
    RodState& s = s_;
    s.v[2] -= half_g_dt_;
    for (int c = 0; c < 3; ++c) s.r[c] += p_.dt_T * s.v[c];
    rotate_rigid();
    s.v[2] -= half_g_dt_;
  }
  // Angular half kick with the body inertia: L += dt/2 T, i.e. omega_par += dt/2 T_par / I_par,
  // omega_perp += dt/2 T_perp / I_perp.
  void kick_angular(double half_dt);
  // Caches L = I_perp omega_perp + I_par omega_par u and the rotation of the free symmetric top.
  void prepare_rotation();
  // The exact torque-free motion of a symmetric top over dt: u turns about the fixed L by
  // |L| dt / I_perp, omega_par is constant, omega_perp = (L - I_par omega_par u) / I_perp.
  void rotate_rigid();
  void compute_forces_friction(bool update_history);
  void gather_keeping_history();
  void rebuild_if_needed();
  void plan_free_flight(double min_clearance);

  const BedImageGrid& grid_;
  DynamicsParams p_;
  int n_;
  double s_k_[kMaxConstituents];
  double half_axis_, d_S_, inv_M_, inv_I_, M_, I_;
  RodState s_;
  double F_[3] = {0, 0, 0}, T_[3] = {0, 0, 0};  // contact force and torque (gravity apart)
  double half_g_dt_ = 0;
  double rot_w2_ = 0, rot_c_ = 1, rot_s_ = 0;  // rotation coefficients of the current omega
  CandidateList cand_;
  int contacts_ = 0;
  // Friction state. History per (candidate slot, constituent) pair, index i * n + k: the
  // tangential spring xi [d_L] and the force evaluation it was last in contact at. A pair not in
  // contact at the previous evaluation starts from xi = 0 (a contact that ends resets its
  // spring); a candidate-list rebuild carries the springs of the contacts that persist.
  bool friction_ = false;
  double I_par_ = 0, inv_I_par_ = 0;
  std::vector<double> hist_;
  std::vector<std::int64_t> stamp_;
  std::int64_t eval_ = 0;
  struct SavedSpring {
    std::int32_t sphere;
    int k;
    double x, y, z, xi[3];
  };
  std::vector<SavedSpring> saved_;
  double L_[3] = {0, 0, 0}, e_[3] = {0, 0, 1}, L_mag_ = 0, w_par_ = 0;
  double rig_c_ = 1, rig_s_ = 0;  // cos and sin of |L| dt / I_perp
  int sliding_ = 0;
  double Ft_[3] = {0, 0, 0};
  double max_alpha_ = 0;
  // Steps left in which no contact can begin (free flight): forces are gravity alone, exactly
  // what compute_forces would return, so skipping the contact search changes nothing.
  std::int64_t free_steps_ = 0;
};

template <class OnContact>
RodIntegrator::Nearest RodIntegrator::scan_overlaps(OnContact&& on_contact) const {
  const double rx = s_.r[0], ry = s_.r[1], rz = s_.r[2];
  const double ux = s_.u[0], uy = s_.u[1], uz = s_.u[2];
  const double h = half_axis_;
  const std::size_t nc = cand_.size();
  const double* cx = cand_.x.data();
  const double* cy = cand_.y.data();
  const double* cz = cand_.z.data();
  const double* reach2 = cand_.reach2.data();
  Nearest nearest;
  for (std::size_t i = 0; i < nc; ++i) {
    // Capsule filter: distance from the sphere centre to the axis segment.
    const double dx = cx[i] - rx, dy = cy[i] - ry, dz = cz[i] - rz;
    const double t = std::clamp(dx * ux + dy * uy + dz * uz, -h, h);
    const double px = dx - t * ux, py = dy - t * uy, pz = dz - t * uz;
    const double clear2 = px * px + py * py + pz * pz - reach2[i];
    if (clear2 < nearest.clear2) {
      nearest.clear2 = clear2;
      nearest.i = i;
    }
    if (clear2 >= 0.0) continue;
    const double reach = cand_.reach[i];
    for (int k = 0; k < n_; ++k) {
      const double s = s_k_[k];
      const double ex = s * ux - dx, ey = s * uy - dy, ez = s * uz - dz;  // x_k - X_j
      const double d2 = ex * ex + ey * ey + ez * ez;
      if (d2 >= reach2[i]) continue;
      const double d = std::sqrt(d2);
      const double inv_d = 1.0 / d;
      on_contact(i, k, s, ex * inv_d, ey * inv_d, ez * inv_d, reach - d);
    }
  }
  return nearest;
}

template <class F>
void RodIntegrator::for_each_contact(F&& f) const {
  const double* u = s_.u;
  for (std::size_t i = 0; i < cand_.size(); ++i) {
    const double dx = cand_.x[i] - s_.r[0], dy = cand_.y[i] - s_.r[1], dz = cand_.z[i] - s_.r[2];
    for (int k = 0; k < n_; ++k) {
      const double ex = s_k_[k] * u[0] - dx, ey = s_k_[k] * u[1] - dy, ez = s_k_[k] * u[2] - dz;
      const double d2 = ex * ex + ey * ey + ez * ez;
      if (d2 >= cand_.reach2[i]) continue;
      const double d = std::sqrt(d2);
      Contact c{
          k, static_cast<int>(i), cand_.sphere[i], {ex / d, ey / d, ez / d}, cand_.reach[i] - d};
      f(c);
    }
  }
}

}  // namespace rodperc
