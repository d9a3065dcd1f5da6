#include "dem/rod_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace rodperc {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// With dissipation the mechanical energy of a rod can only fall (up to the O(dt^2) integration
// error, ~1e-6 M g d_L at dt = t_c/50). A rise of more than this (in M g d_L, i.e. a gain of
// 0.1 d_L of height) means the integration is unstable: the task fails instead of reporting
// rods shot out of the bed.
constexpr double kEnergyGrowthLimit = 0.1;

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
ContactCount count_contacts(const RodView& view, double* polar_deg) {
  ContactCount out;
  int last_cand[kMaxConstituents * 8];
  int n_last = 0;
  view.for_each_contact([&](const Contact& c) {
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

double energy(const RodView& view, const RodGeometry& g) {
  // Elastic energy included: a rod started (or sampled) inside a contact is not a runaway.
  return view.kinetic_energy() + g.M_m_L * view.state().r[2] + view.elastic_energy();
}

}  // namespace

RodRun::RodRun(const RodRunTask& task)
    : task_(task),
      arrest_(task.in->run.eps_arrest_d_L, task.in->run.rest_time_T,
              task.in->run.unpause_descent_d_L),
      perc_(task.g->I_perp_m_L_d_L2, task.in->run.contact_sample_per_rod),
      td_(task.g->dt_T, task.in->run.trap_window_T, task.in->run.confirm_window_T,
          task.in->run.trap_threshold_V) {}

void RodRun::begin(int ir, const RodView& view) {
  const RunParams& rp = task_.in->run;
  TaskResult& res = *task_.res;
  const int n_samples = task_.sampling.n_samples;
  ir_ = ir;
  rod_ = task_.rod_begin + ir;
  rr_ = &res.rods[ir];
  for (double& a : rr_->contact_polar_trap_deg) a = kNaN;
  td_ = TrapDetector(task_.g->dt_T, rp.trap_window_T, rp.confirm_window_T, rp.trap_threshold_V);
  arrest_.begin_rod();
  perc_.begin_rod();
  const std::size_t at = static_cast<std::size_t>(ir) * n_samples;
  tz_ = &res.traj_z_d_L[at];
  tth_ = &res.traj_theta_deg[at];
  tvz_ = &res.traj_vz_V[at];
  // Full trajectory of a traced rod (nullptr: not traced).
  const bool traced = ir < res.n_trace;
  tx_ = traced ? &res.trace_x_d_L[at] : nullptr;
  ty_ = traced ? &res.trace_y_d_L[at] : nullptr;
  tu_[0] = traced ? &res.trace_ux[at] : nullptr;
  tu_[1] = traced ? &res.trace_uy[at] : nullptr;
  tu_[2] = traced ? &res.trace_uz[at] : nullptr;
  sample(view, 0);
  arrest_.record(0.0, view.state().r);
  energy0_ = energy(view, *task_.g);
  step_ = 0;
  to_sample_ = task_.sampling.sample_steps;  // countdowns: no integer division per step
  to_tick_ = task_.tick_steps;
  failed_ = confirmed_ = false;
  why_.clear();
}

void RodRun::sample(const RodView& view, int j) {
  const RunParams& rp = task_.in->run;
  const RodState& s = view.state();
  double th, psi;
  axis_angles(s.u, th, psi);
  tz_[j] = static_cast<float>(s.r[2]);
  tth_[j] = static_cast<float>(th);
  tvz_[j] = static_cast<float>(s.v[2]);
  if (tx_) {
    tx_[j] = static_cast<float>(s.r[0]);
    ty_[j] = static_cast<float>(s.r[1]);
    for (int c = 0; c < 3; ++c) tu_[c][j] = static_cast<float>(s.u[c]);
  }
  const double t_s = static_cast<double>(j * task_.sampling.sample_steps) * task_.g->dt_T;
  RodResult& rr = *rr_;
  if (rr.entry_time_T >= 0 && rr.inst_trap_time_T < 0 && s.r[2] < 0 &&
      std::fabs(s.v[2]) < rp.trap_threshold_V) {
    rr.inst_trap_time_T = t_s;
    rr.inst_trap_depth_d_L = -s.r[2];
  }
  const bool moving = td_.state() == TrapDetector::State::Moving;
  if (moving && s.r[2] < -rp.percolating_depth_d_L && std::fabs(s.v[2]) > rp.percolating_vz_V)
    perc_.add(t_s, s, th, view);
}

void RodRun::advance_plain(std::int64_t k, std::int64_t entry_iter) {
  if (entry_iter > 0) rr_->entry_time_T = static_cast<double>(step_ + entry_iter) * task_.g->dt_T;
  td_.advance_within_bin(k);
  to_sample_ -= k;
  to_tick_ -= k;
  step_ += k;
}

void RodRun::after_event(const RodView& view, bool ok) {
  const RunParams& rp = task_.in->run;
  const RodGeometry& g = *task_.g;
  const double dt = g.dt_T;
  const std::int64_t step = ++step_;
  if (!ok) {
    failed_ = true;
    std::ostringstream os;
    os << "rod " << rod_ << " at t = " << static_cast<double>(step) * dt << " T: runaway overlap "
       << view.max_overlap_d_L() / g.d_S_d_L
       << " d_S exceeds max_overlap_fraction = " << rp.max_overlap_fraction
       << " (time step too large or forces non-physical)";
    why_ = os.str();
    return;
  }
  const RodState& s = view.state();
  RodResult& rr = *rr_;
  if (rr.entry_time_T < 0 && s.r[2] < 0) rr.entry_time_T = static_cast<double>(step) * dt;
  if (td_.state() == TrapDetector::State::Stopped) {
    const double speed = std::sqrt(s.v[0] * s.v[0] + s.v[1] * s.v[1] + s.v[2] * s.v[2]);
    const double spin =
        std::sqrt(s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2]) * (0.5 * g.l_d_L);
    td_.feed_motion(speed, spin);
  }
  td_.feed_vz(step, s.r[2], std::fabs(s.v[2]));
  if (--to_tick_ == 0) {
    to_tick_ = task_.tick_steps;
    arrest_.record(static_cast<double>(step) * dt, s.r);
  }
  if (--to_sample_ == 0) {
    to_sample_ = task_.sampling.sample_steps;
    const double e = energy(view, g);
    if (!finite_state(s) || e > energy0_ + kEnergyGrowthLimit * g.M_m_L) {
      failed_ = true;
      std::ostringstream os;
      os << "rod " << rod_ << " at t = " << static_cast<double>(step) * dt
         << " T: " << (finite_state(s) ? "mechanical energy grew by " : "non-finite state")
         << (finite_state(s) ? (e - energy0_) / g.M_m_L : 0.0)
         << (finite_state(s) ? " M g d_L (runaway: time step too large, dt_fraction = "
                             : " (dt_fraction = ")
         << rp.dt_fraction << ")";
      why_ = os.str();
      return;
    }
    sample(view, static_cast<int>(step / task_.sampling.sample_steps));
  }
  if (td_.state() == TrapDetector::State::Confirmed) confirmed_ = true;
}

double RodRun::finish(const RodView& view) {
  const RunParams& rp = task_.in->run;
  RodResult& rr = *rr_;
  const std::int64_t last = step_;
  rr.steps = last;  // the task's steps and rod_steps: combine_rods
  const RodState& s = view.state();
  const double t_last = static_cast<double>(last) * task_.g->dt_T;
  if (arrest_.last_time_T() < t_last) arrest_.record(t_last, s.r);
  if (td_.stopped_or_confirmed()) {
    rr.trapped = 1;
    rr.frozen = td_.state() == TrapDetector::State::Confirmed ? 1 : 0;
    rr.trap_time_T = td_.stop_time_T();
    rr.trap_depth_d_L = td_.stop_depth_d_L();
    axis_angles(s.u, rr.theta_trap_deg, rr.psi_trap_deg);
    const ContactCount cc = count_contacts(view, rr.contact_polar_trap_deg);
    rr.Z_trap = cc.Z;
    rr.distinct_trap = cc.distinct;
    // A frozen rod stays where it is: its remaining samples repeat the frozen state (the
    // centre at the freeze, the axis of the last sample, as theta does).
    const std::int64_t js = last / task_.sampling.sample_steps;
    for (int j = static_cast<int>(js) + 1; j < task_.sampling.n_samples; ++j) {
      tz_[j] = static_cast<float>(s.r[2]);
      tth_[j] = tth_[js];
      tvz_[j] = 0.f;
      if (tx_) {
        tx_[j] = static_cast<float>(s.r[0]);
        ty_[j] = static_cast<float>(s.r[1]);
        for (int c = 0; c < 3; ++c) tu_[c][j] = tu_[c][js];
      }
    }
  }
  rr.false_stops = td_.false_stops();
  rr.final_z_d_L = s.r[2];
  {
    double psi_end;
    axis_angles(s.u, rr.theta_end_deg, psi_end);
    const ContactCount cc = count_contacts(view, nullptr);
    rr.Z_end = cc.Z;
    rr.distinct_end = cc.distinct;
  }
  // Arrest: a frozen rod rests for ever, so its rest lasts at least as long as the run's.
  const ArrestResult ar = arrest_.finish();
  rr.arrest_time_T = ar.t_arrest_T;
  rr.arrest_depth_d_L = -ar.z_arrest_d_L;
  rr.unpaused = ar.unpaused ? 1 : 0;
  rr.caged = !rr.trapped && ar.rest_T >= rp.rest_time_T * (1 - 1e-12) ? 1 : 0;
  rr.arrested = rr.trapped || rr.caged ? 1 : 0;
  return ar.t_arrest_T;
}

void commit_rod(PercolatingSampler& perc, double t_arrest_T, const RodRunTask& task,
                std::int64_t rod, int ir) {
  TaskResult& res = *task.res;
  RodResult& rr = res.rods[static_cast<std::size_t>(ir)];
  const std::size_t points_before = res.contact_points.size();
  perc.commit_before(t_arrest_T, task.in->seed, rod, rr.perc, res.contact_points);
  rr.contact_count = static_cast<std::int32_t>((res.contact_points.size() - points_before) / 3);
}

}  // namespace rodperc
