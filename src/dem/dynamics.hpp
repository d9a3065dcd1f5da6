#pragma once
// The constants of one task's dynamics: the contact laws, gravity, the time step and the
// numerical knobs of the step (docs/physics.md sections 3, 4). Plain data: the step
// (src/dem/rod_step.hpp) gets them as LaneParams.
#include <cstdint>

#include "dem/contact_law.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {

struct DynamicsParams {
  LinearSpringDashpot law;  // k_n, gamma_n, clipping (Hertz: their values at alpha_ref)
  // mu = 0 (the default): frictionless, the axis-perpendicular rotation of docs/physics.md
  // section 4. mu > 0: the tangential law and the full rigid-body rotation of sections 3.1, 4.1.
  TangentialSpringDashpot tangential;
  ContactModel contact = ContactModel::Hooke;
  double alpha_ref_d_L = 0;  // Hertz: the overlap at which it has the Hooke stiffness
  double gravity = 1.0;      // in units of g (1 in a real run; 0 for isolated collision tests)
  double dt_T = 0;
  double skin_d_L = 0.08;
  double max_overlap_d_L = 0;    // runaway overlap: the step reports failure beyond it
  bool skip_free_flight = true;  // skip the contact search while no contact can begin

  bool friction() const { return tangential.mu > 0; }
};

// mu > 0 turns friction on with k_t = kt_ratio k_n and gamma_t = gammat_ratio gamma_n. The
// normal law is the geometry's (RodGeometry::contact_model, which also set its dt).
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
  double reach;   // (d_S + d_j) / 2
};

}  // namespace rodperc
