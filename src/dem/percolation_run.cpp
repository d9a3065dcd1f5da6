#include "dem/percolation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/random.hpp"
#include "dem/arrest_tracker.hpp"
#include "dem/bed_image_grid.hpp"
#include "dem/percolating_sampler.hpp"
#include "dem/rod_integrator.hpp"
#include "dem/trap_detector.hpp"

namespace rodperc {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// With dissipation the mechanical energy of a rod can only fall (up to the O(dt^2) integration
// error, ~1e-6 M g d_L at dt = t_c/50). A rise of more than this (in M g d_L, i.e. a gain of
// 0.1 d_L of height) means the integration is unstable: the task fails instead of reporting
// rods shot out of the bed.
constexpr double kEnergyGrowthLimit = 0.1;

void check_run_params(const RunParams& p) {
  auto bad = [](const std::string& name, double v, const std::string& range) {
    std::ostringstream os;
    os << name << " = " << v << " is invalid: " << range;
    throw InputError(os.str());
  };
  if (p.n_rods < 1 || p.n_rods > 100000000) bad("rods", p.n_rods, "need 1 <= rods <= 1e8");
  if (!(p.t_end_T > 0) || !(p.t_end_T <= 1e7))
    bad("t_end", p.t_end_T, "need 0 < t_end <= 1e7 (units of T)");
  if (!(p.sample_dt_T > 0) || !(p.sample_dt_T <= p.t_end_T))
    bad("sample_dt", p.sample_dt_T, "need 0 < sample_dt <= t_end");
  if (!(p.trap_window_T > 0)) bad("trap_window", p.trap_window_T, "need > 0");
  if (!(p.trap_threshold_V > 0)) bad("trap_threshold", p.trap_threshold_V, "need > 0");
  if (!(p.confirm_window_T >= 0)) bad("confirm_window", p.confirm_window_T, "need >= 0");
  if (!(p.percolating_vz_V >= 0)) bad("percolating_vz", p.percolating_vz_V, "need >= 0");
  if (!(p.skin_d_L > 0) || p.skin_d_L > 1) bad("skin", p.skin_d_L, "need 0 < skin <= 1 d_L");
  if (p.contact_sample_per_rod < 0 || p.contact_sample_per_rod > 1000)
    bad("contact_sample_per_rod", p.contact_sample_per_rod, "need 0..1000");
  if (!(p.max_overlap_fraction > 0))
    bad("max_overlap_fraction", p.max_overlap_fraction, "need > 0");
  if (!(p.drop_gap_d_L >= 0) || p.drop_gap_d_L > 1000)
    bad("drop_gap", p.drop_gap_d_L, "need 0 <= drop_gap <= 1000 d_L");
  if (!(p.eps_arrest_d_L > 0) || p.eps_arrest_d_L > 10)
    bad("eps_arrest", p.eps_arrest_d_L, "need 0 < eps_arrest <= 10 d_L");
  if (!(p.rest_time_T > 0)) bad("rest_time", p.rest_time_T, "need rest_time > 0 (units of T)");
  if (!(p.arrest_resolution_T > 0) || p.arrest_resolution_T > 0.01)
    bad("arrest_resolution", p.arrest_resolution_T, "need 0 < arrest_resolution <= 0.01 T");
  if (!(p.unpause_descent_d_L > 0)) bad("unpause_descent", p.unpause_descent_d_L, "need > 0 d_L");
  if (p.trace_rods < 0 || p.trace_rods > 100000000)
    bad("trace_rods", p.trace_rods, "need 0 <= trace_rods <= 1e8");
}

// theta in [0, 90] after folding u and -u; psi in [-180, 180] of the folded axis.
void axis_angles(const double u[3], double& theta_deg, double& psi_deg) {
  const double sgn = u[2] < 0 ? -1.0 : 1.0;
  theta_deg = std::acos(std::fmin(1.0, std::fabs(u[2]))) * kRadToDeg;
  psi_deg = std::atan2(sgn * u[1], sgn * u[0]) * kRadToDeg;
}

bool finite_state(const RodState& s) {
  double acc = 0;
  for (int c = 0; c < 3; ++c) acc += s.r[c] + s.u[c] + s.v[c] + s.w[c];
  return std::isfinite(acc);
}

struct ContactCount {
  std::int32_t Z = 0;         // constituent-bed-sphere pairs in contact
  std::int32_t distinct = 0;  // distinct bed spheres (images counted once each)
};

// Contacts of the rod as it is; polar angles on the bed spheres into polar_deg (first
// kTrapContactSlots contacts) when given.
ContactCount count_contacts(const RodIntegrator& integ, double* polar_deg) {
  ContactCount out;
  int last_cand[kMaxConstituents * 8];
  int n_last = 0;
  integ.for_each_contact([&](const Contact& c) {
    if (polar_deg && out.Z < kTrapContactSlots)
      polar_deg[out.Z] = std::acos(std::fmax(-1.0, std::fmin(1.0, c.n[2]))) * kRadToDeg;
    ++out.Z;
    bool seen = false;
    for (int i = 0; i < n_last; ++i) seen = seen || last_cand[i] == c.candidate;
    if (!seen && n_last < kMaxConstituents * 8) {
      last_cand[n_last++] = c.candidate;
      ++out.distinct;
    }
  });
  return out;
}

}  // namespace

TaskSampling task_sampling(const RunParams& run, const RodGeometry& geom) {
  TaskSampling s;
  const double dt = geom.dt_T;
  s.n_steps = static_cast<std::int64_t>(std::ceil(run.t_end_T / dt - 1e-9));
  s.sample_steps = std::max<std::int64_t>(1, std::llround(run.sample_dt_T / dt));
  s.n_samples = static_cast<int>(s.n_steps / s.sample_steps) + 1;
  s.interval_T = static_cast<double>(s.sample_steps) * dt;
  return s;
}

RodGeometry task_geometry(const TaskInput& in) {
  check_run_params(in.run);
  return RodGeometry::from_A(in.size_ratio, in.A, in.n, in.material, in.run.dt_fraction,
                             in.run.mass_model());
}

std::int64_t arrest_tick_steps(const RunParams& run, const RodGeometry& geom) {
  return std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::floor(run.arrest_resolution_T / geom.dt_T)));
}

RodState initial_rod_state(const PeriodicBox& box, const RodGeometry& geom, std::uint64_t seed,
                           std::int64_t rod, double drop_gap_d_L) {
  RandomStream rs(seed, StreamKind::Rod, static_cast<std::uint64_t>(rod));
  RodState s;
  s.r[0] = rs.uniform() * box.Lx_d_L;
  s.r[1] = rs.uniform() * box.Ly_d_L;
  s.r[2] = drop_gap_d_L + 0.5 * geom.l_d_L;
  rs.unit_vector(s.u[0], s.u[1], s.u[2]);
  return s;
}

TaskResult run_task(const Bed& bed, const TaskInput& in, int rod_begin, int rod_end,
                    const RodProgress& progress, const InitialState& initial) {
  const auto t0 = std::chrono::steady_clock::now();
  TaskResult res;
  res.input = in;
  res.geometry = task_geometry(in);
  res.bed_id = bed.id;
  const RodGeometry& g = res.geometry;
  const RunParams& rp = in.run;
  if (rod_end < 0) rod_end = rp.n_rods;
  if (rod_begin < 0 || rod_begin > rod_end || rod_end > rp.n_rods)
    throw InputError("rod range [" + std::to_string(rod_begin) + ", " + std::to_string(rod_end) +
                     ") is outside [0, " + std::to_string(rp.n_rods) + ")");
  res.input.n = g.n;

  const BedImageGrid grid(bed);
  const DynamicsParams dyn =
      make_dynamics(g, in.material, rp.clip_attractive, rp.skin_d_L, rp.max_overlap_fraction, rp.mu,
                    rp.kt_ratio, rp.gammat_ratio);
  const double dt = g.dt_T;
  const TaskSampling sampling = task_sampling(rp, g);
  const std::int64_t n_steps = sampling.n_steps;
  const std::int64_t sample_steps = sampling.sample_steps;
  const std::int64_t tick_steps = arrest_tick_steps(rp, g);
  const int n_samples = sampling.n_samples;
  const int n_rods = rod_end - rod_begin;
  res.n_samples = n_samples;
  res.rods.resize(n_rods);
  res.traj_z_d_L.assign(static_cast<std::size_t>(n_rods) * n_samples, 0.f);
  res.traj_theta_deg.assign(res.traj_z_d_L.size(), 0.f);
  res.traj_vz_V.assign(res.traj_z_d_L.size(), 0.f);
  // Traced rods: index < trace_rods, i.e. the first n_trace rods of this range.
  res.n_trace = std::clamp(std::min(rp.trace_rods, rod_end) - rod_begin, 0, n_rods);
  const std::size_t trace_size = static_cast<std::size_t>(res.n_trace) * n_samples;
  for (auto* v : {&res.trace_x_d_L, &res.trace_y_d_L, &res.trace_ux, &res.trace_uy, &res.trace_uz})
    v->assign(trace_size, 0.f);
  const double half_l = 0.5 * g.l_d_L;
  const double thr = rp.trap_threshold_V;

  RodIntegrator integ(grid, g, dyn);
  ArrestTracker arrest(rp.eps_arrest_d_L, rp.rest_time_T, rp.unpause_descent_d_L);
  PercolatingSampler perc(g.I_perp_m_L_d_L2, rp.contact_sample_per_rod);
  for (int ir = 0; ir < n_rods; ++ir) {
    const std::int64_t rod = rod_begin + ir;
    RodResult& rr = res.rods[ir];
    for (double& a : rr.contact_polar_trap_deg) a = kNaN;
    integ.reset(initial ? initial(rod)
                        : initial_rod_state(bed.box, g, in.seed, rod, rp.drop_gap_d_L));
    TrapDetector td(dt, rp.trap_window_T, rp.confirm_window_T, thr);
    arrest.begin_rod();
    perc.begin_rod();
    float* tz = &res.traj_z_d_L[static_cast<std::size_t>(ir) * n_samples];
    float* tth = &res.traj_theta_deg[static_cast<std::size_t>(ir) * n_samples];
    float* tvz = &res.traj_vz_V[static_cast<std::size_t>(ir) * n_samples];
    // Full trajectory of a traced rod (nullptr: not traced).
    const bool traced = ir < res.n_trace;
    const std::size_t trace_at = traced ? static_cast<std::size_t>(ir) * n_samples : 0;
    float* tx = traced ? &res.trace_x_d_L[trace_at] : nullptr;
    float* ty = traced ? &res.trace_y_d_L[trace_at] : nullptr;
    float* tu[3] = {traced ? &res.trace_ux[trace_at] : nullptr,
                    traced ? &res.trace_uy[trace_at] : nullptr,
                    traced ? &res.trace_uz[trace_at] : nullptr};
    auto sample = [&](int j) {
      const RodState& s = integ.state();
      double th, psi;
      axis_angles(s.u, th, psi);
      tz[j] = static_cast<float>(s.r[2]);
      tth[j] = static_cast<float>(th);
      tvz[j] = static_cast<float>(s.v[2]);
      if (traced) {
        tx[j] = static_cast<float>(s.r[0]);
        ty[j] = static_cast<float>(s.r[1]);
        for (int c = 0; c < 3; ++c) tu[c][j] = static_cast<float>(s.u[c]);
      }
      const double t_s = static_cast<double>(j * sample_steps) * dt;
      if (rr.entry_time_T >= 0 && rr.inst_trap_time_T < 0 && s.r[2] < 0 &&
          std::fabs(s.v[2]) < thr) {
        rr.inst_trap_time_T = t_s;
        rr.inst_trap_depth_d_L = -s.r[2];
      }
      const bool moving = td.state() == TrapDetector::State::Moving;
      if (moving && s.r[2] < -rp.percolating_depth_d_L && std::fabs(s.v[2]) > rp.percolating_vz_V)
        perc.add(t_s, s, th, integ);
    };

    sample(0);
    arrest.record(0.0, integ.state().r);
    // Elastic energy included: a rod started (or sampled) inside a contact is not a runaway.
    const double energy0 =
        integ.kinetic_energy() + g.M_m_L * integ.state().r[2] + integ.elastic_energy();
    std::int64_t step = 0;
    std::int64_t to_sample = sample_steps;  // countdowns: no integer division in the step loop
    std::int64_t to_tick = tick_steps;
    bool failed = false;
    std::string why;
    for (step = 1; step <= n_steps; ++step) {
      // Fast path: a stretch of provable free flight in which nothing is recorded but the trap
      // window's |v_z| sum (no sample, no arrest tick, no bin end, no entry, not stopped).
      // Bitwise the same as stepping one at a time: the same free steps, the same additions
      // in the same order.
      if (rr.entry_time_T >= 0 && td.state() == TrapDetector::State::Moving) {
        const std::int64_t k = std::min({integ.free_flight_steps_left(), to_sample - 1, to_tick - 1,
                                         td.steps_to_bin_end() - 1, n_steps - step});
        if (k > 0) {
          integ.free_run(k, td.bin_sum());
          td.advance_within_bin(k);
          to_sample -= k;
          to_tick -= k;
          step += k;
        }
      }
      if (!integ.step()) {
        failed = true;
        std::ostringstream os;
        os << "rod " << rod << " at t = " << static_cast<double>(step) * dt
           << " T: runaway overlap " << integ.max_overlap_d_L() / g.d_S_d_L
           << " d_S exceeds max_overlap_fraction = " << rp.max_overlap_fraction
           << " (time step too large or forces non-physical)";
        why = os.str();
        break;
      }
      const RodState& s = integ.state();
      if (rr.entry_time_T < 0 && s.r[2] < 0) rr.entry_time_T = static_cast<double>(step) * dt;
      if (td.state() == TrapDetector::State::Stopped) {
        const double speed = std::sqrt(s.v[0] * s.v[0] + s.v[1] * s.v[1] + s.v[2] * s.v[2]);
        const double spin = std::sqrt(s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2]) * half_l;
        td.feed_motion(speed, spin);
      }
      td.feed_vz(step, s.r[2], std::fabs(s.v[2]));
      if (--to_tick == 0) {
        to_tick = tick_steps;
        arrest.record(static_cast<double>(step) * dt, s.r);
      }
      if (--to_sample == 0) {
        to_sample = sample_steps;
        const double energy = integ.kinetic_energy() + g.M_m_L * s.r[2] + integ.elastic_energy();
        if (!finite_state(s) || energy > energy0 + kEnergyGrowthLimit * g.M_m_L) {
          failed = true;
          std::ostringstream os;
          os << "rod " << rod << " at t = " << static_cast<double>(step) * dt
             << " T: " << (finite_state(s) ? "mechanical energy grew by " : "non-finite state")
             << (finite_state(s) ? (energy - energy0) / g.M_m_L : 0.0)
             << (finite_state(s) ? " M g d_L (runaway: time step too large, dt_fraction = "
                                 : " (dt_fraction = ")
             << rp.dt_fraction << ")";
          why = os.str();
          break;
        }
        sample(static_cast<int>(step / sample_steps));
      }
      if (td.state() == TrapDetector::State::Confirmed) break;
    }
    if (failed) {
      res.status = "failed";
      res.failure_reason = why;
      res.rods.resize(ir + 1);
      break;
    }
    const std::int64_t last = std::min(step, n_steps);
    rr.steps = last;
    const RodState& s = integ.state();
    const double t_last = static_cast<double>(last) * dt;
    if (arrest.last_time_T() < t_last) arrest.record(t_last, s.r);
    if (td.stopped_or_confirmed()) {
      rr.trapped = 1;
      rr.frozen = td.state() == TrapDetector::State::Confirmed ? 1 : 0;
      rr.trap_time_T = td.stop_time_T();
      rr.trap_depth_d_L = td.stop_depth_d_L();
      axis_angles(s.u, rr.theta_trap_deg, rr.psi_trap_deg);
      const ContactCount cc = count_contacts(integ, rr.contact_polar_trap_deg);
      rr.Z_trap = cc.Z;
      rr.distinct_trap = cc.distinct;
      // A frozen rod stays where it is: its remaining samples repeat the frozen state (the
      // centre at the freeze, the axis of the last sample, as theta does).
      const std::int64_t js = last / sample_steps;
      for (int j = static_cast<int>(js) + 1; j < n_samples; ++j) {
        tz[j] = static_cast<float>(s.r[2]);
        tth[j] = tth[js];
        tvz[j] = 0.f;
        if (traced) {
          tx[j] = static_cast<float>(s.r[0]);
          ty[j] = static_cast<float>(s.r[1]);
          for (int c = 0; c < 3; ++c) tu[c][j] = tu[c][js];
        }
      }
    }
    rr.false_stops = td.false_stops();
    rr.final_z_d_L = s.r[2];
    {
      double psi_end;
      axis_angles(s.u, rr.theta_end_deg, psi_end);
      const ContactCount cc = count_contacts(integ, nullptr);
      rr.Z_end = cc.Z;
      rr.distinct_end = cc.distinct;
    }
    // Arrest: a frozen rod rests for ever, so its rest lasts at least as long as the run's.
    const ArrestResult ar = arrest.finish();
    rr.arrest_time_T = ar.t_arrest_T;
    rr.arrest_depth_d_L = -ar.z_arrest_d_L;
    rr.unpaused = ar.unpaused ? 1 : 0;
    rr.caged = !rr.trapped && ar.rest_T >= rp.rest_time_T * (1 - 1e-12) ? 1 : 0;
    rr.arrested = rr.trapped || rr.caged ? 1 : 0;
    const std::size_t points_before = res.contact_points.size();
    perc.commit_before(ar.t_arrest_T, in.seed, rod, rr.perc, res.contact_points);
    rr.contact_count = static_cast<std::int32_t>((res.contact_points.size() - points_before) / 3);
    if (progress) progress(ir + 1);
  }
  combine_rods(res, dt);  // the task's sums from the rods' own, in rod order
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace rodperc
