#pragma once
// One rod of a RodBlock as the bookkeeping reads it between steps (RodRun, PercolatingSampler,
// tests): its state, the totals of its last force evaluation, its contacts and energies. A
// snapshot taken by RodBlock::sync; the contacts and springs are read from the block, so a view
// is valid until the block steps again or moves the rod.
#include <array>
#include <cstdint>
#include <vector>

#include "dem/bed_image_grid.hpp"
#include "dem/dynamics.hpp"
#include "dem/rod_lanes.hpp"
#include "dem/rod_state.hpp"

namespace rodperc {

class RodView {
 public:
  RodView(const LaneParams& params, LawKind law, double M_m_L, double gravity)
      : P_(&params), law_(law), M_(M_m_L), gravity_(gravity) {}

  // The rod of `lane` of L, whose candidate list is `cand`.
  void capture(const RodLanes& L, int lane, const CandidateList& cand);

  const RodState& state() const { return s_; }
  const CandidateList& candidates() const { return *cand_; }
  // Total force incl. gravity [m_L g] and torque about the centre [m_L g d_L] of the last
  // evaluation.
  std::array<double, 3> force() const { return {F_[0], F_[1], F_[2] - M_ * gravity_}; }
  const double* torque() const { return T_; }
  int contacts() const { return contacts_; }  // constituent-sphere pairs in the last evaluation
  double max_overlap_d_L() const { return max_alpha_; }
  std::int64_t free_flight_steps_left() const { return free_steps_; }
  bool friction() const { return law_ == LawKind::HookeFriction || law_ == LawKind::HertzFriction; }
  // Contacts at the Coulomb limit and the sum of the tangential forces [m_L g] of the last
  // evaluation; 0 without friction.
  int sliding_contacts() const { return sliding_; }
  const double* tangential_force() const { return Ft_; }

  // Energies in m_L g d_L, for the energy checks. With friction the kinetic energy counts the
  // spin about the axis (I_par) and the elastic energy the tangential springs.
  double kinetic_energy() const;
  double rotational_energy() const;  // I_perp |omega_perp|^2 / 2 + I_par omega_par^2 / 2
  double elastic_energy() const;

  // Calls f(const Contact&) for every contact at the current state, in slot then constituent
  // order (the step's own overlap test).
  template <class F>
  void for_each_contact(F&& f) const {
    gather_contacts();
    for (const Contact& c : contacts_now_) f(c);
  }

 private:
  void gather_contacts() const;

  const LaneParams* P_;
  LawKind law_;
  double M_, gravity_;
  const RodLanes* L_ = nullptr;
  int lane_ = 0;
  const CandidateList* cand_ = nullptr;
  RodState s_;
  double F_[3] = {0, 0, 0}, T_[3] = {0, 0, 0}, Ft_[3] = {0, 0, 0};
  int contacts_ = 0, sliding_ = 0;
  double max_alpha_ = 0;
  std::int64_t free_steps_ = 0;
  mutable std::vector<Contact> contacts_now_;  // keeps its capacity: no allocation per call
};

}  // namespace rodperc
