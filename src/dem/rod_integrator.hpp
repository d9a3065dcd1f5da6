#pragma once
// One rod against a frozen bed: contact forces and the symplectic step (docs/physics.md sections 3, 4).
// The hot loop works on plain arrays (the rod's CandidateList) and allocates nothing: the
// candidate vectors keep their capacity between rebuilds.
#include <array>
#include <cmath>
#include <cstdint>

#include "dem/bed_image_grid.hpp"
#include "dem/contact_law.hpp"
#include "dem/rod_state.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {

struct DynamicsParams {
  LinearSpringDashpot law;
  double gravity = 1.0;   // in units of g (1 in a real run; 0 for isolated collision tests)
  double dt_T = 0;
  double skin_d_L = 0.08;
  double max_overlap_d_L = 0;  // runaway overlap: the step reports failure beyond it
  bool skip_free_flight = true;  // skip the contact search while no contact can begin
};

DynamicsParams make_dynamics(const RodGeometry& geom, const Material& mat, bool clip_attractive,
                             double skin_d_L, double max_overlap_fraction);

// A contact of constituent k with a candidate bed-sphere image.
struct Contact {
  int constituent;
  int candidate;   // slot in the candidate list (one image of one bed sphere)
  int sphere;      // bed sphere index
  double n[3];     // unit normal from the bed sphere centre to the constituent centre
  double alpha;    // overlap [d_L]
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
  bool step() {
    if (free_steps_ > 0) {
      free_step();
      return true;
    }
    return full_step();
  }

  // k free-flight steps in a row (k <= free_flight_steps_left()), adding each step's |v_z| to
  // `abs_vz_sum` in order (the trap detector's running bin sum).
  void free_run(std::int64_t k, double& abs_vz_sum) {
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

  // Energies in m_L g d_L: for the energy-conservation check.
  double kinetic_energy() const;
  double elastic_energy() const;

  // Calls f(const Contact&) for every contact at the current state (not used in the step).
  template <class F>
  void for_each_contact(F&& f) const;

 private:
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
  void compute_forces();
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
  double max_alpha_ = 0;
  // Steps left in which no contact can begin (free flight): forces are gravity alone, exactly
  // what compute_forces would return, so skipping the contact search changes nothing.
  std::int64_t free_steps_ = 0;
};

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
      Contact c{k, static_cast<int>(i), cand_.sphere[i], {ex / d, ey / d, ez / d}, cand_.reach[i] - d};
      f(c);
    }
  }
}

}  // namespace rodperc
