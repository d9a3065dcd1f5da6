#include "dem/rod_integrator.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace rodperc {

DynamicsParams make_dynamics(const RodGeometry& geom, const Material& mat, bool clip_attractive,
                             double skin_d_L, double max_overlap_fraction, double mu,
                             double kt_ratio, double gammat_ratio) {
  DynamicsParams p;
  p.law = LinearSpringDashpot{mat.k_n_reduced(), mat.gamma_n_reduced(), clip_attractive};
  if (!(mu >= 0) || !std::isfinite(mu))
    throw InputError("mu = " + std::to_string(mu) + " is invalid: need a finite mu >= 0");
  if (mu > 0) {
    if (!(kt_ratio > 0) || !std::isfinite(kt_ratio))
      throw InputError("kt_ratio = " + std::to_string(kt_ratio) +
                       " is invalid: need k_t / k_n > 0");
    if (!(gammat_ratio >= 0) || !std::isfinite(gammat_ratio))
      throw InputError("gammat_ratio = " + std::to_string(gammat_ratio) +
                       " is invalid: need gamma_t / gamma_n >= 0");
    p.tangential = TangentialSpringDashpot{kt_ratio * p.law.k_n, gammat_ratio * p.law.gamma_n, mu};
  }
  p.gravity = 1.0;
  p.dt_T = geom.dt_T;
  if (!(skin_d_L > 0) || skin_d_L > 1.0)
    throw InputError("skin_d_L = " + std::to_string(skin_d_L) +
                     " is invalid: need 0 < skin <= 1 d_L");
  p.skin_d_L = skin_d_L;
  p.max_overlap_d_L = max_overlap_fraction * geom.d_S_d_L;
  return p;
}

RodIntegrator::RodIntegrator(const BedImageGrid& grid, const RodGeometry& geom,
                             const DynamicsParams& p)
    : grid_(grid), p_(p), n_(geom.n) {
  for (int k = 0; k < n_; ++k) s_k_[k] = geom.offsets_d_L[k];
  half_axis_ = geom.half_axis_d_L;
  d_S_ = geom.d_S_d_L;
  M_ = geom.M_m_L;
  I_ = geom.I_perp_m_L_d_L2;
  inv_M_ = 1.0 / M_;
  inv_I_ = 1.0 / I_;
  half_g_dt_ = 0.5 * p_.gravity * p_.dt_T;
  cand_.x.reserve(64);
  cand_.y.reserve(64);
  cand_.z.reserve(64);
  cand_.reach.reserve(64);
  cand_.reach2.reserve(64);
  cand_.sphere.reserve(64);
  friction_ = p_.tangential.mu > 0;
  if (friction_) {
    I_par_ = geom.I_par_m_L_d_L2;
    if (!(I_par_ > 0)) throw InputError("friction needs the axial inertia I_par > 0");
    inv_I_par_ = 1.0 / I_par_;
    hist_.reserve(3 * 256 * static_cast<std::size_t>(n_));
    stamp_.reserve(256 * static_cast<std::size_t>(n_));
    saved_.reserve(4 * static_cast<std::size_t>(n_));
  }
}

void RodIntegrator::reset(const RodState& s) {
  s_ = s;
  free_steps_ = 0;
  if (friction_) {
    // A new state: no history. The springs of contacts present now start at zero.
    grid_.gather(s_.r, s_.u, half_axis_, d_S_, p_.skin_d_L, cand_);
    eval_ = 0;
    hist_.assign(3 * cand_.size() * n_, 0.0);
    stamp_.assign(cand_.size() * n_, -1);
    compute_forces_friction(false);
    prepare_rotation();
    return;
  }
  grid_.gather(s_.r, s_.u, half_axis_, d_S_, p_.skin_d_L, cand_);
  compute_forces();
  rot_w2_ = s_.w[0] * s_.w[0] + s_.w[1] * s_.w[1] + s_.w[2] * s_.w[2];
  if (rot_w2_ > 0.0) rotation_coefficients(rot_w2_, rot_c_, rot_s_);
}

void RodIntegrator::plan_free_flight(double min_clearance) {
  // Spheres outside the list are at least skin - (|dr| + h |du|) away from every constituent.
  const double dr = std::sqrt((s_.r[0] - cand_.r0[0]) * (s_.r[0] - cand_.r0[0]) +
                              (s_.r[1] - cand_.r0[1]) * (s_.r[1] - cand_.r0[1]) +
                              (s_.r[2] - cand_.r0[2]) * (s_.r[2] - cand_.r0[2]));
  const double du = std::sqrt((s_.u[0] - cand_.u0[0]) * (s_.u[0] - cand_.u0[0]) +
                              (s_.u[1] - cand_.u0[1]) * (s_.u[1] - cand_.u0[1]) +
                              (s_.u[2] - cand_.u0[2]) * (s_.u[2] - cand_.u0[2]));
  // 0.9: margin for round-off and for the half-step velocity lag of the bound below.
  const double budget = 0.9 * std::min(min_clearance, p_.skin_d_L - dr - half_axis_ * du);
  if (!(budget > 0)) {
    free_steps_ = 0;
    return;
  }
  // In free flight omega is constant and v changes by gravity only, so after a time tau every
  // constituent has moved at most (|v| + h |omega|) tau + g tau^2 / 2.
  double speed = std::sqrt(s_.v[0] * s_.v[0] + s_.v[1] * s_.v[1] + s_.v[2] * s_.v[2]) +
                 half_axis_ * std::sqrt(s_.w[0] * s_.w[0] + s_.w[1] * s_.w[1] + s_.w[2] * s_.w[2]);
  const double g = std::fabs(p_.gravity);
  speed += g * p_.dt_T;  // the half-step velocity lags the end-of-step one by g dt / 2
  const double tau = g > 0 ? 2.0 * budget / (speed + std::sqrt(speed * speed + 2.0 * g * budget))
                           : (speed > 0 ? budget / speed : 1e6);
  // One step less than the bound: the position is updated before the next force evaluation.
  free_steps_ =
      std::max<std::int64_t>(0, static_cast<std::int64_t>(std::min(tau / p_.dt_T, 1e6)) - 1);
}

void RodIntegrator::rebuild_if_needed() {
  // A constituent centre moves by at most |dr| + h |du|; the list is exact while that stays
  // below the skin. Testing each half against skin/2 avoids two square roots per step.
  const double dr0 = s_.r[0] - cand_.r0[0], dr1 = s_.r[1] - cand_.r0[1],
               dr2 = s_.r[2] - cand_.r0[2];
  const double du0 = s_.u[0] - cand_.u0[0], du1 = s_.u[1] - cand_.u0[1],
               du2 = s_.u[2] - cand_.u0[2];
  const double half = 0.5 * p_.skin_d_L;
  const double lim2 = half * half;
  if (dr0 * dr0 + dr1 * dr1 + dr2 * dr2 > lim2 ||
      half_axis_ * half_axis_ * (du0 * du0 + du1 * du1 + du2 * du2) > lim2) {
    if (friction_)
      gather_keeping_history();
    else
      grid_.gather(s_.r, s_.u, half_axis_, d_S_, p_.skin_d_L, cand_);
  }
}

void RodIntegrator::finish_forces(const double F[3], const double T[3], int contacts,
                                  double max_alpha, const Nearest& nearest) {
  for (int c = 0; c < 3; ++c) {
    F_[c] = F[c];
    T_[c] = T[c];
  }
  contacts_ = contacts;
  max_alpha_ = max_alpha;
  if (contacts == 0 && p_.skip_free_flight) {
    // Clearance of the nearest candidate: sqrt(d^2) - reach, with d^2 = clear2 + reach^2.
    const std::size_t i = nearest.i;
    const double clearance =
        cand_.size() ? std::sqrt(nearest.clear2 + cand_.reach2[i]) - cand_.reach[i] : 1e300;
    plan_free_flight(clearance);  // with friction |omega| bounds h |omega_perp|: constant too
  } else {
    free_steps_ = 0;
  }
}

void RodIntegrator::compute_forces() {
  double F[3] = {0, 0, 0};  // contact forces only; gravity is applied in the kicks
  double T[3] = {0, 0, 0};
  int contacts = 0;
  double max_alpha = 0;
  const double ux = s_.u[0], uy = s_.u[1], uz = s_.u[2];
  const Nearest nearest =
      scan_overlaps([&](std::size_t, int, double s, double nx, double ny, double nz, double alpha) {
        // Constituent velocity v + omega x (s u).
        const double ax = s * ux, ay = s * uy, az = s * uz;
        const double vkx = s_.v[0] + (s_.w[1] * az - s_.w[2] * ay);
        const double vky = s_.v[1] + (s_.w[2] * ax - s_.w[0] * az);
        const double vkz = s_.v[2] + (s_.w[0] * ay - s_.w[1] * ax);
        const double alpha_dot = -(vkx * nx + vky * ny + vkz * nz);
        const double f = p_.law.force(alpha, alpha_dot);
        const double fx = f * nx, fy = f * ny, fz = f * nz;
        F[0] += fx;
        F[1] += fy;
        F[2] += fz;
        T[0] += ay * fz - az * fy;
        T[1] += az * fx - ax * fz;
        T[2] += ax * fy - ay * fx;
        ++contacts;
        max_alpha = std::max(max_alpha, alpha);
      });
  finish_forces(F, T, contacts, max_alpha, nearest);
}

void RodIntegrator::rotation_coefficients(double w2, double& c, double& sa_over_w) const {
  const double dt = p_.dt_T;
  const double a2 = w2 * dt * dt;
  if (a2 < 1e-4) {
    // Taylor to a^6: exact to round-off for a < 0.01 and much cheaper than sin/cos.
    c = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0)));
    sa_over_w = dt * (1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0 - a2 * (1.0 / 5040.0))));
  } else {
    const double wn = std::sqrt(w2);
    c = std::cos(wn * dt);
    sa_over_w = std::sin(wn * dt) / wn;
  }
}

bool RodIntegrator::full_step() {
  const double dt = p_.dt_T;
  const double hm = 0.5 * dt * inv_M_, hi = 0.5 * dt * inv_I_;
  RodState& s = s_;
  // Without contacts at the last evaluation F_ = T_ = 0: the kicks would add zeros and omega,
  // with it the cached rotation coefficients, is unchanged.
  if (contacts_ > 0) {
    for (int c = 0; c < 3; ++c) {
      s.v[c] += hm * F_[c];
      s.w[c] += hi * T_[c];
    }
    rot_w2_ = s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2];
    if (rot_w2_ > 0.0) rotation_coefficients(rot_w2_, rot_c_, rot_s_);
  }
  s.v[2] -= half_g_dt_;
  for (int c = 0; c < 3; ++c) s.r[c] += dt * s.v[c];
  if (rot_w2_ > 0.0) rotate_axis();
  rebuild_if_needed();
  compute_forces();
  if (contacts_ > 0) {
    for (int c = 0; c < 3; ++c) {
      s.v[c] += hm * F_[c];
      s.w[c] += hi * T_[c];
    }
    // Keep omega perpendicular to u (removes the round-off spin a torque kick leaves). In free
    // flight omega is untouched and the rotation about omega keeps it perpendicular.
    const double wu = s.w[0] * s.u[0] + s.w[1] * s.u[1] + s.w[2] * s.u[2];
    for (int c = 0; c < 3; ++c) s.w[c] -= wu * s.u[c];
    // The rotation coefficients of this omega serve the steps that follow.
    rot_w2_ = s.w[0] * s.w[0] + s.w[1] * s.w[1] + s.w[2] * s.w[2];
    if (rot_w2_ > 0.0) rotation_coefficients(rot_w2_, rot_c_, rot_s_);
  }
  s.v[2] -= half_g_dt_;
  return max_alpha_ <= p_.max_overlap_d_L;
}

double RodIntegrator::kinetic_energy() const {
  double v2 = 0, w2 = 0;
  for (int c = 0; c < 3; ++c) {
    v2 += s_.v[c] * s_.v[c];
    w2 += s_.w[c] * s_.w[c];
  }
  if (friction_) {
    const double wp = s_.w[0] * s_.u[0] + s_.w[1] * s_.u[1] + s_.w[2] * s_.u[2];
    return 0.5 * M_ * v2 + 0.5 * I_ * (w2 - wp * wp) + 0.5 * I_par_ * wp * wp;
  }
  return 0.5 * M_ * v2 + 0.5 * I_ * w2;
}

double RodIntegrator::elastic_energy() const {
  double e = 0;
  for_each_contact([&](const Contact& c) { e += 0.5 * p_.law.k_n * c.alpha * c.alpha; });
  if (friction_) {
    // The tangential springs of the contacts of the last force evaluation.
    for (std::size_t idx = 0; idx < stamp_.size(); ++idx) {
      if (stamp_[idx] != eval_) continue;
      const double* xi = &hist_[3 * idx];
      e += 0.5 * p_.tangential.k_t * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
    }
  }
  return e;
}

// ---- Friction: docs/physics.md sections 3.1 and 4.1 ----------------------------------------

void RodIntegrator::gather_keeping_history() {
  // The springs of the pairs in contact at the last evaluation, keyed by bed sphere, image
  // position and constituent (the slots of the new list differ).
  saved_.clear();
  const std::size_t nc = cand_.size();
  for (std::size_t i = 0; i < nc; ++i)
    for (int k = 0; k < n_; ++k) {
      const std::size_t idx = i * n_ + k;
      if (stamp_[idx] != eval_) continue;
      const double* xi = &hist_[3 * idx];
      saved_.push_back(
          {cand_.sphere[i], k, cand_.x[i], cand_.y[i], cand_.z[i], {xi[0], xi[1], xi[2]}});
    }
  grid_.gather(s_.r, s_.u, half_axis_, d_S_, p_.skin_d_L, cand_);
  const std::size_t m = cand_.size();
  hist_.assign(3 * m * n_, 0.0);
  stamp_.assign(m * n_, -1);
  constexpr double kSameImage_d_L = 1e-9;  // images are built as centre + box shifts
  for (const SavedSpring& sv : saved_) {
    for (std::size_t i = 0; i < m; ++i) {
      if (cand_.sphere[i] != sv.sphere || std::fabs(cand_.x[i] - sv.x) > kSameImage_d_L ||
          std::fabs(cand_.y[i] - sv.y) > kSameImage_d_L ||
          std::fabs(cand_.z[i] - sv.z) > kSameImage_d_L)
        continue;
      const std::size_t idx = i * n_ + sv.k;
      for (int c = 0; c < 3; ++c) hist_[3 * idx + c] = sv.xi[c];
      stamp_[idx] = eval_;
      break;
    }
  }
}

void RodIntegrator::compute_forces_friction(bool update_history) {
  double F[3] = {0, 0, 0};
  double T[3] = {0, 0, 0};
  double Ftx = 0, Fty = 0, Ftz = 0;
  int contacts = 0, sliding = 0;
  double max_alpha = 0;
  const std::int64_t prev = eval_++;
  const double ux = s_.u[0], uy = s_.u[1], uz = s_.u[2];
  const double wx = s_.w[0], wy = s_.w[1], wz = s_.w[2];
  const double a = 0.5 * d_S_;  // constituent radius
  const double dt = p_.dt_T;
  const TangentialSpringDashpot& tl = p_.tangential;
  const Nearest nearest = scan_overlaps([&](std::size_t i, int k, double s, double nx, double ny,
                                            double nz, double alpha) {
    // Contact point: the middle of the overlap, a - alpha/2 from the constituent centre along
    // -n (MercuryDPM's convention); rho is its lever arm from the centre of mass.
    const double b = a - 0.5 * alpha;
    const double qx = s * ux - b * nx, qy = s * uy - b * ny, qz = s * uz - b * nz;
    const double vcx = s_.v[0] + (wy * qz - wz * qy);
    const double vcy = s_.v[1] + (wz * qx - wx * qz);
    const double vcz = s_.v[2] + (wx * qy - wy * qx);
    const double vn = vcx * nx + vcy * ny + vcz * nz;
    const double fn = p_.law.force(alpha, -vn);  // w x n has no normal part: alpha_dot as before
    const double vtx = vcx - vn * nx, vty = vcy - vn * ny, vtz = vcz - vn * nz;
    const std::size_t idx = i * n_ + k;
    double* xi = &hist_[3 * idx];
    if (stamp_[idx] != prev) {
      xi[0] = xi[1] = xi[2] = 0.0;  // a new contact
    } else {
      // Rotate the spring into the current tangent plane, keeping its length.
      const double old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
      const double xn = xi[0] * nx + xi[1] * ny + xi[2] * nz;
      xi[0] -= xn * nx;
      xi[1] -= xn * ny;
      xi[2] -= xn * nz;
      const double new2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
      if (new2 > 0.0) {
        const double sc = std::sqrt(old2 / new2);
        xi[0] *= sc;
        xi[1] *= sc;
        xi[2] *= sc;
      }
    }
    stamp_[idx] = eval_;
    if (update_history) {
      xi[0] += vtx * dt;
      xi[1] += vty * dt;
      xi[2] += vtz * dt;
    }
    double ftx = -tl.k_t * xi[0] - tl.gamma_t * vtx;
    double fty = -tl.k_t * xi[1] - tl.gamma_t * vty;
    double ftz = -tl.k_t * xi[2] - tl.gamma_t * vtz;
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const double limit = tl.mu * std::fabs(fn);
    if (ft2 > limit * limit) {
      // Coulomb: the force at the limit, the spring set consistently with it.
      const double sc = limit / std::sqrt(ft2);
      ftx *= sc;
      fty *= sc;
      ftz *= sc;
      const double inv_kt = 1.0 / tl.k_t;
      xi[0] = -(ftx + tl.gamma_t * vtx) * inv_kt;
      xi[1] = -(fty + tl.gamma_t * vty) * inv_kt;
      xi[2] = -(ftz + tl.gamma_t * vtz) * inv_kt;
      ++sliding;
    }
    const double fx = fn * nx + ftx, fy = fn * ny + fty, fz = fn * nz + ftz;
    F[0] += fx;
    F[1] += fy;
    F[2] += fz;
    Ftx += ftx;
    Fty += fty;
    Ftz += ftz;
    T[0] += qy * fz - qz * fy;
    T[1] += qz * fx - qx * fz;
    T[2] += qx * fy - qy * fx;
    ++contacts;
    max_alpha = std::max(max_alpha, alpha);
  });
  Ft_[0] = Ftx;
  Ft_[1] = Fty;
  Ft_[2] = Ftz;
  sliding_ = sliding;
  finish_forces(F, T, contacts, max_alpha, nearest);
}

void RodIntegrator::kick_angular(double half_dt) {
  RodState& s = s_;
  const double tp = T_[0] * s.u[0] + T_[1] * s.u[1] + T_[2] * s.u[2];
  for (int c = 0; c < 3; ++c)
    s.w[c] += half_dt * ((T_[c] - tp * s.u[c]) * inv_I_ + tp * s.u[c] * inv_I_par_);
}

void RodIntegrator::prepare_rotation() {
  const RodState& s = s_;
  w_par_ = s.w[0] * s.u[0] + s.w[1] * s.u[1] + s.w[2] * s.u[2];
  for (int c = 0; c < 3; ++c) L_[c] = I_ * (s.w[c] - w_par_ * s.u[c]) + I_par_ * w_par_ * s.u[c];
  L_mag_ = std::sqrt(L_[0] * L_[0] + L_[1] * L_[1] + L_[2] * L_[2]);
  if (!(L_mag_ > 0.0)) return;
  for (int c = 0; c < 3; ++c) e_[c] = L_[c] / L_mag_;
  // Precession rate |L| / I_perp: cos and sin of the angle over one step.
  const double Om = L_mag_ * inv_I_;
  double sa_over_w;
  rotation_coefficients(Om * Om, rig_c_, sa_over_w);
  rig_s_ = sa_over_w * Om;
}

void RodIntegrator::rotate_rigid() {
  if (!(L_mag_ > 0.0)) return;
  RodState& s = s_;
  const double ex = e_[0], ey = e_[1], ez = e_[2];
  const double eu = ex * s.u[0] + ey * s.u[1] + ez * s.u[2];
  const double cx = ey * s.u[2] - ez * s.u[1];
  const double cy = ez * s.u[0] - ex * s.u[2];
  const double cz = ex * s.u[1] - ey * s.u[0];
  const double k1 = eu * (1.0 - rig_c_);
  const double ux = s.u[0] * rig_c_ + cx * rig_s_ + ex * k1;
  const double uy = s.u[1] * rig_c_ + cy * rig_s_ + ey * k1;
  const double uz = s.u[2] * rig_c_ + cz * rig_s_ + ez * k1;
  const double q = 0.5 * (3.0 - (ux * ux + uy * uy + uz * uz));  // Newton step to |u| = 1
  s.u[0] = ux * q;
  s.u[1] = uy * q;
  s.u[2] = uz * q;
  // omega from the conserved L and omega_par with the new axis.
  for (int c = 0; c < 3; ++c)
    s.w[c] = w_par_ * s.u[c] + (L_[c] - I_par_ * w_par_ * s.u[c]) * inv_I_;
}

bool RodIntegrator::full_step_friction() {
  const double dt = p_.dt_T;
  const double hm = 0.5 * dt * inv_M_;
  RodState& s = s_;
  if (contacts_ > 0) {
    for (int c = 0; c < 3; ++c) s.v[c] += hm * F_[c];
    kick_angular(0.5 * dt);
    prepare_rotation();
  }
  s.v[2] -= half_g_dt_;
  for (int c = 0; c < 3; ++c) s.r[c] += dt * s.v[c];
  rotate_rigid();
  rebuild_if_needed();
  compute_forces_friction(true);
  if (contacts_ > 0) {
    for (int c = 0; c < 3; ++c) s.v[c] += hm * F_[c];
    kick_angular(0.5 * dt);
    prepare_rotation();
  }
  s.v[2] -= half_g_dt_;
  return max_alpha_ <= p_.max_overlap_d_L;
}

}  // namespace rodperc
