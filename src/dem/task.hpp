#pragma once
// The inputs and the result of one percolation task (docs/physics.md sections 6 and 7).
// Plain structs: the store decides how they land on disk. Units in the names: _d_L, _T, _V
// (V = sqrt(g d_L)), _deg.
#include <cstdint>
#include <string>
#include <vector>

#include "core/units.hpp"
#include "geometry/rod_geometry.hpp"

namespace rodperc {

struct RunParams {
  int n_rods = 1000;
  double t_end_T = 200.0;
  double sample_dt_T = 0.05;
  double dt_fraction = 1.0 / 50.0;     // dt = t_c * dt_fraction
  double trap_window_T = 1.2;          // window of the mean |v_z| criterion
  double trap_threshold_V = 2.2e-4;    // |v_z| threshold
  double confirm_window_T = 5.0;       // whole-motion confirmation before freezing
  double percolating_vz_V = 2.2e-2;    // |v_z| above this (and below z = -d_L) = percolating
  double percolating_depth_d_L = 1.0;  // centre of mass below z = -this
  bool clip_attractive = false;        // clip the spring-dashpot force at zero
  double skin_d_L = 0.08;              // candidate-list skin
  int contact_sample_per_rod = 8;      // bounded random sample of contact points, per rod
  double max_overlap_fraction = 0.5;   // overlap / d_S beyond which the task fails (runaway)
  double drop_gap_d_L = 1.0;           // initial centre height z = drop_gap + l/2
  // Arrest (docs/physics.md section 8): the centre stays within eps_arrest of its final
  // position from t_arrest on; positions are checked every arrest_resolution (not the stored
  // sample interval). Caged: not trapped but at rest for rest_time at the end of the run.
  double eps_arrest_d_L = 0.05;
  double rest_time_T = 10.0;
  double arrest_resolution_T = 0.01;
  double unpause_descent_d_L = 0.5;  // descent after a rest of rest_time that counts as unpaused
  bool mass_sum_of_spheres = false;  // MassModel: default uniform cylinder
  bool inertia_sum_of_spheres = false;
  // Full trajectories (unwrapped x, y and the axis u per sample) for the rods with index <
  // trace_rods; 0 for none (the campaign default: 20 bytes per traced sample in the store).
  int trace_rods = 0;
  // Friction (docs/physics.md sections 3.1, 4.1): mu = 0 is the frictionless model, bit for bit.
  // The ratios are dimensionless: k_t = kt_ratio k_n, gamma_t = gammat_ratio gamma_n (defaults
  // 2/7 and 1/2, LAMMPS pair gran's Kt = NULL and gamma_t = NULL).
  double mu = 0.0;
  double kt_ratio = 2.0 / 7.0;
  double gammat_ratio = 0.5;
  // The normal contact law (docs/physics.md section 3): Hooke, the linear spring-dashpot of the
  // paper, or Hertz (LAMMPS pair gran/hertz/history). Enters the task id only when not Hooke,
  // so the ids of every store written before the choice existed stay what they were.
  ContactModel contact = ContactModel::Hooke;
  MassModel mass_model() const { return {mass_sum_of_spheres, inertia_sum_of_spheres}; }
};

// How run_task integrates the rods: both take the one step (src/dem/rod_step.hpp). Scalar: rod
// after rod (the reference). Simd: blocks of rods, one per lane of a vector register
// (src/dem/rod_block.hpp), bitwise the same results by construction (each lane does the scalar
// step's operations, in its order, no fused multiply-add), so the path is not a physics input
// and stays out of the task id; the store records which one ran (TaskResult::dem_lanes).
enum class DemPath : std::uint8_t { Scalar, Simd };

struct TaskInput {
  double size_ratio = 7.0;  // R
  double A = 3.01;          // aspect ratio; Lstar = A / R
  int n = 5;                // constituents (kAutoN: the paper's rule)
  std::uint64_t seed = 1;   // rod initial conditions (and the default bed)
  Material material;
  RunParams run;
  DemPath dem_path = DemPath::Simd;
};

// Histogram layout shared by the task result and the index.
constexpr int kThetaBins = 18;         // rod polar angle, 0..90 deg, 5 deg bins
constexpr int kContactAngleBins = 36;  // contact polar angle on the bed sphere, 0..180 deg
constexpr int kMaxZ = 16;              // contacts at trap above this are counted in the last bin
constexpr int kTrapContactSlots = 16;  // contact polar angles stored per trapped rod

struct PercolatingStats {
  // Over percolating samples (taken every sample_dt).
  std::int64_t samples = 0;
  std::int64_t theta_hist[kThetaBins] = {};
  double vz_sum_by_theta_V[kThetaBins] = {};
  std::int64_t contact_angle_hist[kContactAngleBins] = {};
  double Z_sum = 0;  // sum of Z over samples: <Z> = Z_sum / samples
  // Samples with at least one contact: the paper's <Z> (1 to 2) is Z_sum / samples_in_contact;
  // rods are in free flight most of the time, so Z_sum / samples is ~0.05.
  std::int64_t samples_in_contact = 0;
  // Raw moments of v (units V) and of the rotational energy (units m_L g d_L), so that
  // K_rot/K_tra about the mean velocity follows exactly (docs/physics.md section 8).
  double v_sum[3] = {};
  double vv_sum[6] = {};   // xx, yy, zz, xy, xz, yz
  double v2v_sum[3] = {};  // |v|^2 v
  double v4_sum = 0;       // |v|^4
  double omega2_sum = 0;   // |omega|^2, units 1/T^2
  double Erot2_sum = 0;    // (I omega^2 / 2)^2
  void add(const PercolatingStats& o);
};

struct RodResult {
  std::uint8_t trapped = 0;        // confirmed (or still stopped at the end of the run)
  double trap_time_T = -1;         // start of the trap window; -1 if not trapped
  double trap_depth_d_L = 0;       // -z at the start of the trap window
  std::int32_t Z_trap = 0;         // constituent-bed-sphere contacts at trap
  std::int32_t distinct_trap = 0;  // distinct bed spheres touched at trap
  double theta_trap_deg = 0;       // polar angle of the axis, folded to [0, 90]
  double psi_trap_deg = 0;         // azimuth, [-180, 180]
  double contact_polar_trap_deg[kTrapContactSlots];  // first Z_trap entries valid, NaN padded
  double entry_time_T = -1;      // centre of mass first crosses z = 0; -1 if never
  double inst_trap_time_T = -1;  // paper's instantaneous criterion: first |v_z| < threshold in bed
  double inst_trap_depth_d_L = 0;
  std::int32_t false_stops = 0;  // window criterion met, then moved on
  double final_z_d_L = 0;
  std::uint8_t frozen = 0;  // confirmed and no longer integrated
  // Arrest (docs/physics.md section 8), defined for every rod (a rod resting on top of the bed
  // too: its arrest depth is negative).
  double arrest_time_T = -1;      // from then on within eps_arrest of the final position
  double arrest_depth_d_L = 0;    // -z at arrest_time
  std::uint8_t arrested = 0;      // trapped or caged
  std::uint8_t caged = 0;         // not trapped, at rest >= rest_time at the end of the run
  std::uint8_t unpaused = 0;      // rested >= rest_time, then descended > unpause_descent
  std::int32_t Z_end = 0;         // contacts at the end of integration (run end or freeze)
  std::int32_t distinct_end = 0;  // distinct bed spheres touched then
  double theta_end_deg = 0;       // axis polar angle then, folded to [0, 90]
  // What the rod adds to its task's aggregates (combine_rods): its own percolating statistics
  // (summed from zero over its samples), the steps it was integrated, its sampled contact
  // points (entries of TaskResult::contact_points, in rod order). A block of rods carries
  // them so that its task can be summed in rod order whatever the blocks were.
  PercolatingStats perc;
  std::int64_t steps = 0;
  std::int32_t contact_count = 0;
};

struct TaskResult {
  TaskInput input;
  RodGeometry geometry;
  std::string bed_id;
  std::string status = "done";  // "done" or "failed"
  std::string failure_reason;

  std::vector<RodResult> rods;
  PercolatingStats perc;
  // Contact points (unit vectors from the bed sphere centre) of percolating samples.
  std::vector<float> contact_points;  // x y z triples
  // Trajectories, row-major [rod][sample]: z [d_L], theta [deg], v_z [V].
  int n_samples = 0;
  std::vector<float> traj_z_d_L, traj_theta_deg, traj_vz_V;
  // Full trajectories of the traced rods (the first n_trace rods of the result, those with
  // index < run.trace_rods), row-major [rod][sample], the same samples as traj_*: the centre's
  // unwrapped x, y [d_L] and the axis u (unit vector, not folded: theta = acos|u_z|).
  int n_trace = 0;
  std::vector<float> trace_x_d_L, trace_y_d_L, trace_ux, trace_uy, trace_uz;

  // Rods per vector register of the SIMD path that ran the task (2 SSE2, 4 AVX2, 8 AVX-512);
  // 0: the scalar path. Either gives bitwise the same results.
  std::int32_t dem_lanes = 0;
  std::int64_t steps = 0;      // time steps taken
  std::int64_t rod_steps = 0;  // rod-steps integrated (frozen rods excluded)
  double t_reached_T = 0;
  double wall_s = 0;
  std::int64_t kinetic_stats_samples = 0;

  // Derived.
  int trapped_count() const;
  int arrested_count() const;
  int caged_count() const;
  int unpaused_count() const;
  double trap_depth_mean_d_L() const;  // NaN if none trapped
  // K_rot / K_tra from the moments (NaN if no samples).
  double Krot_over_Ktra() const;
  double v_rms_V() const;
  double omega_rms_T() const;
};

// The per-task aggregates of a result from its rods, in rod order: perc = 0 + rods[0].perc +
// rods[1].perc + ... (each PercolatingStats::add in that order), steps = the longest rod's,
// rod_steps = the sum, t_reached_T = steps * dt_T. run_task ends with it, and a task run in
// blocks is combined with it over the concatenated rods, so both give the same bytes: the
// per-rod partials do not depend on which block computed them, and the order of the sum is
// the rods' order in both.
void combine_rods(TaskResult& r, double dt_T);

}  // namespace rodperc
