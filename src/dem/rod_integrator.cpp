#include "dem/rod_integrator.hpp"

namespace rodperc {

RodIntegrator::RodIntegrator(const BedImageGrid& grid, const RodGeometry& geom,
                             const DynamicsParams& p, LaneKernel kernel)
    : block_(grid, geom, p, kernel, 1) {
  view_ = &block_.sync(0, 0);
}

void RodIntegrator::reset(const RodState& s) {
  block_.start(0, 0, s);
  view_ = &block_.sync(0, 0);
}

bool RodIntegrator::step() {
  block_.step(0, 1, false, false);
  view_ = &block_.sync(0, 0);
  return block_.lanes(0).failed == 0;
}

}  // namespace rodperc
