#pragma once
// State of one rigid linear rod in reduced units (d_L, T, V = d_L/T). The axis u is a unit
// vector. Frictionless, omega is kept perpendicular to u (no spin about the axis: every force
// passes through the axis, docs/physics.md section 4); with friction omega has all three
// components and omega . u is the spin about the axis (section 4.1). The rod is axisymmetric,
// so its orientation about u never enters the forces.
namespace rodperc {

struct RodState {
  double r[3] = {0, 0, 0};  // centre of mass [d_L], unwrapped
  double u[3] = {0, 0, 1};  // axis
  double v[3] = {0, 0, 0};  // [V]
  double w[3] = {0, 0, 0};  // angular velocity [1/T]
};

}  // namespace rodperc
