#pragma once
// One rod against a frozen bed, a step at a time: the DEM of a rod in a few lines for tests and
// cross-checks (docs/physics.md sections 3, 4). It is a RodBlock of one group of `kernel` with
// the rod in lane 0 (the scalar kernel by default; a vector one runs the rod beside empty lanes),
// so it takes exactly the steps every run takes (src/dem/rod_step.hpp), and a test written on it
// runs on every width.
#include <array>
#include <cstdint>

#include "dem/bed_image_grid.hpp"
#include "dem/dynamics.hpp"
#include "dem/rod_block.hpp"
#include "dem/rod_state.hpp"
#include "dem/rod_view.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {

class RodIntegrator {
 public:
  RodIntegrator(const BedImageGrid& grid, const RodGeometry& geom, const DynamicsParams& p,
                LaneKernel kernel = lane_kernel_scalar());

  // Sets the state, builds the candidate list and evaluates the forces at the new state (a new
  // rod: no spring history).
  void reset(const RodState& s);
  // One velocity-Verlet step. Returns false on a runaway overlap.
  bool step();

  const RodView& view() const { return *view_; }
  const RodState& state() const { return view_->state(); }
  const CandidateList& candidates() const { return view_->candidates(); }
  std::array<double, 3> force() const { return view_->force(); }
  const double* torque() const { return view_->torque(); }
  int contacts() const { return view_->contacts(); }
  std::int64_t free_flight_steps_left() const { return view_->free_flight_steps_left(); }
  double max_overlap_d_L() const { return view_->max_overlap_d_L(); }
  double kinetic_energy() const { return view_->kinetic_energy(); }
  double elastic_energy() const { return view_->elastic_energy(); }
  double rotational_energy() const { return view_->rotational_energy(); }
  bool friction() const { return view_->friction(); }
  int sliding_contacts() const { return view_->sliding_contacts(); }
  const double* tangential_force() const { return view_->tangential_force(); }
  template <class F>
  void for_each_contact(F&& f) const {
    view_->for_each_contact(static_cast<F&&>(f));
  }

 private:
  RodBlock block_;
  const RodView* view_ = nullptr;
};

}  // namespace rodperc
