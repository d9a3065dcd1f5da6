#pragma once
// Glued-sphere rod of docs/physics.md section 2. Lengths carry their unit in the name:
// _d_L (bed diameters) or _cm; masses _g or _m_L (bed-sphere masses).
#include <vector>

#include "core/units.hpp"

namespace rodperc {

constexpr int kMaxConstituents = 64;

// Where the rod's mass and inertia come from (docs/physics.md section 2). The default is the
// paper's stated uniform cylinder; "sum of spheres" is what MercuryDPM's clump tool (MClump,
// pebbles mode) computes for a glued-sphere rod: M = n m_S (overlaps counted twice) and
// I_perp = m_S (sum_k s_k^2 + n d_S^2 / 10). Mass and inertia can be chosen separately so that
// their effects on v_p can be told apart.
struct MassModel {
  bool mass_sum_of_spheres = false;
  bool inertia_sum_of_spheres = false;
};

struct RodGeometry {
  double size_ratio;  // R = d_L / d_S (> 1)
  double A;           // aspect ratio l / d_S
  double Lstar;       // l / d_L = A / R
  int n;              // constituent spheres

  double d_S_d_L;                   // constituent diameter
  double l_d_L;                     // end-to-end length
  double delta_d_L;                 // overlap of neighbouring constituents (0 for n = 1)
  double half_axis_d_L;             // distance from centre to the outermost constituent centre
  std::vector<double> offsets_d_L;  // s_k along u from the centre of mass

  MassModel mass_model;
  double M_g;              // uniform cylinder (n >= 2, default) or sphere (n = 1)
  double I_perp_g_cm2;     // about an axis through the centre, perpendicular to u
  double M_m_L;            // M in units of m_L
  double I_perp_m_L_d_L2;  // I_perp in m_L d_L^2
  // About the axis u (used only with friction, docs/physics.md section 4.1): M_cyl d_S^2 / 8
  // for the uniform cylinder, n m_S d_S^2 / 10 for the sum of spheres (and the sphere).
  double I_par_g_cm2;
  double I_par_m_L_d_L2;

  ContactModel contact_model = ContactModel::Hooke;
  ContactTiming contact;  // constituent vs bed sphere (m_eff of m_S and m_L)
  double dt_s;            // ContactTiming::t_c_dt_s * dt_fraction
  double dt_T;            // dt in units of T

  bool is_sphere() const { return n == 1; }

  // Throws InputError naming the value and the valid range.
  // contact: the normal law, which sets t_c, e and dt (docs/physics.md sections 1, 3.2).
  static RodGeometry from_A(double R, double A, int n, const Material& mat,
                            double dt_fraction = 1.0 / 50.0, MassModel mass = {},
                            ContactModel contact = ContactModel::Hooke);
  static RodGeometry from_Lstar(double R, double Lstar, int n, const Material& mat,
                                double dt_fraction = 1.0 / 50.0, MassModel mass = {},
                                ContactModel contact = ContactModel::Hooke);
};

// The paper's rule (docs/physics.md section 2): 1 for A = 1, 5 for 1 < A < 5, 11 for A >= 5.
int auto_constituents(double A);

// Round to 12 significant digits: values computed by the sweep (range points, A = L* R,
// L* = A / R) lose their last-bit noise, so that L* = 0.43 at R = 7 and A = 3.01 name the
// same task and the store shows 3.01, not 3.0100000000000002. Idempotent.
double round12(double x);

// The L* of a task as stored, shown and grouped by (R, L*) everywhere: round12(A / R). The
// one rule: /tasks/Lstar, the index groups, status and summary must agree on it.
double Lstar_key(double A, double R);
// The aspect ratio of a task given by its L*: round12(L* R) (the sweep's grids, `run --Lstar`).
double A_of_Lstar(double Lstar, double R);

// n = 0 means "auto" in the from_* factories.
constexpr int kAutoN = 0;

}  // namespace rodperc
