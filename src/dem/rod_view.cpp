#include "dem/rod_view.hpp"

#include <cmath>

#include "dem/rod_step.hpp"

namespace rodperc {

void RodView::capture(const RodLanes& L, int lane, const CandidateList& cand) {
  L_ = &L;
  lane_ = lane;
  cand_ = &cand;
  for (int c = 0; c < 3; ++c) {
    s_.r[c] = L.r[c][lane];
    s_.u[c] = L.u[c][lane];
    s_.v[c] = L.v[c][lane];
    s_.w[c] = L.w[c][lane];
    F_[c] = L.F[c][lane];
    T_[c] = L.T[c][lane];
    Ft_[c] = friction() ? L.Ft[c][lane] : 0.0;
  }
  contacts_ = static_cast<int>(L.contacts[lane]);
  sliding_ = friction() ? static_cast<int>(L.sliding[lane]) : 0;
  max_alpha_ = L.max_alpha[lane];
  free_steps_ = static_cast<std::int64_t>(L.free_steps[lane]);
}

void RodView::gather_contacts() const {
  contacts_now_.clear();
  for_each_overlap<ScalarLanes>(
      *L_, *P_, true, lane_, false,
      [&](int i, int k, double, bool, double ex, double ey, double ez, double d, double,
          double reach) {
        contacts_now_.push_back({k,
                                 i,
                                 cand_->sphere[static_cast<std::size_t>(i)],
                                 {ex / d, ey / d, ez / d},
                                 reach - d,
                                 reach});
      });
}

double RodView::kinetic_energy() const {
  double v2 = 0;
  for (int c = 0; c < 3; ++c) v2 += s_.v[c] * s_.v[c];
  return 0.5 * M_ * v2 + rotational_energy();
}

double RodView::rotational_energy() const {
  const double wp = s_.w[0] * s_.u[0] + s_.w[1] * s_.u[1] + s_.w[2] * s_.u[2];
  const double w2 = s_.w[0] * s_.w[0] + s_.w[1] * s_.w[1] + s_.w[2] * s_.w[2];
  if (!friction()) return 0.5 * P_->I_perp * w2;
  return 0.5 * P_->I_perp * (w2 - wp * wp) + 0.5 * P_->I_par * wp * wp;
}

double RodView::elastic_energy() const {
  const bool hertz = law_ == LawKind::HertzFrictionless || law_ == LawKind::HertzFriction;
  double e = 0;
  for_each_contact([&](const Contact& c) {
    e += hertz ? HertzLaw::potential(*P_, c.alpha, c.reach)
               : HookeLaw::potential(*P_, c.alpha, c.reach);
    if (!friction()) return;
    // The spring of the pair, if it was in contact at the last evaluation.
    const std::size_t h =
        (static_cast<std::size_t>(c.candidate) * P_->n + c.constituent) * kMaxLanes + lane_;
    if (L_->hstamp[h] != L_->eval[lane_]) return;
    const double scale = hertz ? HertzLaw::factor(*P_, c.alpha, c.reach) : 1.0;
    e += 0.5 * P_->k_t * scale *
         (L_->hx[h] * L_->hx[h] + L_->hy[h] * L_->hy[h] + L_->hz[h] * L_->hz[h]);
  });
  return e;
}

}  // namespace rodperc
