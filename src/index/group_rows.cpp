#include "index/group_rows.hpp"

#include <algorithm>
#include <limits>

#include "index/jackknife.hpp"

namespace rodperc::index::detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Miss = std::function<void(const std::string&, const std::string&)>;

std::string join_ints(const std::set<long long>& v) {
  std::string s;
  for (long long x : v) {
    if (!s.empty()) s += ';';
    s += std::to_string(x);
  }
  return s;
}

std::vector<double> as_double(const std::vector<int>& v) {
  return std::vector<double>(v.begin(), v.end());
}

template <class T>
std::vector<T> decimate(const std::vector<T>& v, std::size_t every) {
  if (every <= 1) return v;
  std::vector<T> o;
  for (std::size_t i = 0; i < v.size(); i += every) o.push_back(v[i]);
  return o;
}

struct Trapping {
  std::vector<double> arrest_d,
      free_d;  // arrest depths of the arrested rods, final depths of the others
  TrapLengthFit lf;
  std::int64_t N = 0;
};

// Trapping: arrested rods (trapped or caged) at their arrest depth.
Trapping fill_trapping(Table& t, std::size_t row, const std::vector<const TaskResult*>& res,
                       const IndexParams& p, const Miss& miss) {
  std::int64_t N = 0, entered = 0, false_stops = 0, ndet = 0, ncaged = 0, nunpaused = 0;
  std::vector<double> trap_d, free_d, inst_d;
  std::vector<std::int64_t> zh(kMaxZ + 1, 0), dh(kMaxZ + 1, 0), th(kThetaBins, 0),
      ch(kContactAngleBins, 0);
  double zsum = 0, dsum = 0;
  for (const TaskResult* r : res) {
    for (const RodResult& rr : r->rods) {
      ++N;
      if (rr.inst_trap_time_T >= 0) inst_d.push_back(rr.inst_trap_depth_d_L);
      entered += rr.entry_time_T >= 0;
      false_stops += rr.false_stops;
      ndet += rr.trapped;
      ncaged += rr.caged;
      nunpaused += rr.unpaused;
      if (rr.arrested) {
        trap_d.push_back(rr.arrest_depth_d_L);
        // At rest: the trap's contacts for detector-trapped rods, the run end's for caged ones.
        const int Z = rr.trapped ? rr.Z_trap : rr.Z_end;
        const int D = rr.trapped ? rr.distinct_trap : rr.distinct_end;
        const double theta = rr.trapped ? rr.theta_trap_deg : rr.theta_end_deg;
        ++zh[std::clamp(Z, 0, kMaxZ)];
        ++dh[std::clamp(D, 0, kMaxZ)];
        zsum += Z;
        dsum += D;
        ++th[std::clamp(static_cast<int>(theta / 5.0), 0, kThetaBins - 1)];
        if (rr.trapped) {
          for (int k = 0; k < std::min(rr.Z_trap, kTrapContactSlots); ++k) {
            const double a = rr.contact_polar_trap_deg[k];
            if (std::isfinite(a))
              ++ch[std::clamp(static_cast<int>(a / 5.0), 0, kContactAngleBins - 1)];
          }
        }
      } else {
        free_d.push_back(-rr.final_z_d_L);
      }
    }
  }
  const auto ntrap = static_cast<std::int64_t>(trap_d.size());
  const double Nd = static_cast<double>(N);
  t.set_int("rods", row, N);
  t.set_int("entered", row, entered);
  t.set_int("trapped", row, ndet);
  t.set_int("arrested", row, ntrap);
  t.set_int("caged", row, ncaged);
  t.set_int("unpaused", row, nunpaused);
  t.set_int("false_stops", row, false_stops);
  const RegimeCall rc = classify_regime(trap_d, free_d, p.regime);
  t.set_int("passing", row,
            rc.regime == Regime::Passing    ? 1
            : rc.regime == Regime::Trapping ? 0
                                            : -1);
  t.set_str("regime", row, to_string(rc.regime));
  t.set_int("passing_paper", row, ntrap == 0 ? 1 : 0);
  t.set("lambda_lo_d_L", row, rc.lambda_lo_d_L);
  t.set("lambda_hi_d_L", row, rc.lambda_hi_d_L);
  t.set("depth_percolated_d_L", row, rc.depth_percolated_d_L);
  if (N > 0) {
    const double f = static_cast<double>(ndet) / Nd;
    t.set("trapped_fraction", row, f);
    t.set("trapped_fraction_err", row, std::sqrt(f * (1 - f) / Nd));
    const double fa = static_cast<double>(ntrap) / Nd;
    t.set("arrested_fraction", row, fa);
    t.set("arrested_fraction_err", row, std::sqrt(fa * (1 - fa) / Nd));
  }
  if (ntrap > 0) {
    double s = 0, mx = -INFINITY;
    for (double d : trap_d) {
      s += d;
      mx = std::fmax(mx, d);
    }
    t.set("trap_depth_mean_d_L", row, s / static_cast<double>(ntrap));
    t.set("trap_depth_max_d_L", row, mx);
    t.set("Z_trap_mean", row, zsum / static_cast<double>(ntrap));
    t.set("distinct_trap_mean", row, dsum / static_cast<double>(ntrap));
  }
  t.set_int_array("Z_trap_hist", row, zh);
  t.set_int_array("distinct_trap_hist", row, dh);
  t.set_int_array("theta_trap_hist", row, th);
  t.set_array("P_theta_trap", row, density_over_sin(th, 0, 90));
  t.set_int_array("contact_trap_hist", row, ch);
  t.set_array("P_c_trap", row, density_over_sin(ch, 0, 180));

  const TrapLengthFit lf = fit_trap_length(trap_d, free_d, p.trap);
  t.set("lambda_d_L", row, lf.ok ? lf.lambda_d_L : kNaN);
  t.set("lambda_err_d_L", row, lf.ok ? lf.lambda_err_d_L : kNaN);
  t.set("lambda_chi2_dof", row, lf.ok && lf.dof > 0 ? lf.chi2 / lf.dof : kNaN);
  t.set_int("lambda_points", row, lf.points);
  t.set_int("lambda_trapped_in_range", row, lf.trapped_in_range);
  t.set_int("lambda_censored", row, lf.censored);
  t.set("lambda_depth_max_d_L", row, ntrap > 0 ? lf.depth_max_d_L : kNaN);
  t.set("lambda_ml_d_L", row, lf.lambda_ml_d_L);
  t.set("lambda_ml_err_d_L", row, lf.lambda_ml_err_d_L);
  t.set_str("lambda_reason", row, lf.ok ? "" : lf.reason);
  if (!lf.ok) miss("lambda", lf.reason);
  const PaperTrapLengthFit pf = fit_trap_length_paper(trap_d, N, p.trap.min_trapped);
  t.set("lambda_paper_d_L", row, pf.ok ? pf.lambda_d_L : kNaN);
  t.set("lambda_paper_err_d_L", row, pf.ok ? pf.lambda_err_d_L : kNaN);
  t.set_int("lambda_paper_points", row, pf.points);
  const PaperTrapLengthFit inst = fit_trap_length_paper(inst_d, N, p.trap.min_trapped);
  t.set("lambda_inst_d_L", row, inst.ok ? inst.lambda_d_L : kNaN);
  t.set("lambda_inst_err_d_L", row, inst.ok ? inst.lambda_err_d_L : kNaN);
  t.set_int("inst_trapped", row, static_cast<std::int64_t>(inst_d.size()));
  return Trapping{std::move(trap_d), std::move(free_d), lf, N};
}

// Percolation velocity and its collapse.
ZbarCurve fill_velocity(Table& t, std::size_t row, const Group& g,
                        const std::vector<const TaskResult*>& res, const IndexParams& p,
                        bool curves, const Miss& miss) {
  ZbarCurve zc;
  const PercolationVelocity vp = percolation_velocity(res, p.vp, curves ? &zc : nullptr);
  t.set("vp_V", row, vp.ok ? vp.vp_V : kNaN);
  t.set("vp_err_V", row, vp.ok ? vp.vp_err_V : kNaN);
  t.set("vp_err_ols_V", row, vp.ok ? vp.vp_err_ols_V : kNaN);
  t.set_int("vp_points", row, vp.points);
  t.set_int("vp_rods", row, vp.rods);
  t.set("vp_intercept_d_L", row, vp.ok ? vp.intercept_d_L : kNaN);
  t.set("vp_tau_first_T", row, vp.ok ? vp.tau_first_T : kNaN);
  t.set("vp_tau_last_T", row, vp.ok ? vp.tau_last_T : kNaN);
  t.set_str("vp_reason", row, vp.ok ? "" : vp.reason);
  if (!vp.ok) miss("v_p", vp.reason);
  std::string cr;
  if (!vp.ok)
    cr = "no v_p";
  else if (!(g.R > p.R_p))
    cr = "R = " + num(g.R) + " <= R_p = " + num(p.R_p) + ": sqrt(R - R_p) undefined";
  if (cr.empty()) {
    const double s = std::sqrt(g.R - p.R_p);
    t.set("vp_collapsed", row, vp.vp_V / s);
    t.set("vp_collapsed_err", row, vp.vp_err_V / s);
  } else if (vp.ok) {
    miss("v_p/sqrt(R - R_p)", cr);
  }
  t.set_str("vp_collapsed_reason", row, cr);
  return zc;
}

// Statistics of percolating samples, from the pooled moments.
void fill_percolating(Table& t, std::size_t row, const std::vector<const TaskResult*>& res,
                      const Miss& miss) {
  auto pooled = [&](std::size_t skip) {
    TaskResult acc;
    acc.geometry = res.front()->geometry;
    for (std::size_t i = 0; i < res.size(); ++i)
      if (i != skip) acc.perc.add(res[i]->perc);
    return acc;
  };
  const TaskResult all = pooled(res.size());
  const PercolatingStats& ps = all.perc;
  t.set_int("perc_samples", row, ps.samples);
  auto zic = [](const PercolatingStats& s) {
    return s.samples_in_contact > 0 ? s.Z_sum / static_cast<double>(s.samples_in_contact) : kNaN;
  };
  t.set("Z_mean_in_contact", row, zic(ps));
  t.set("Z_mean", row, ps.samples > 0 ? ps.Z_sum / static_cast<double>(ps.samples) : kNaN);
  const double Kr = all.Krot_over_Ktra();
  t.set("Krot_over_Ktra", row, Kr);
  t.set("v_rms_V", row, all.v_rms_V());
  t.set("omega_rms_T", row, all.omega_rms_T());
  std::string kreason;
  if (ps.samples == 0)
    kreason = "no percolating samples";
  else if (!std::isfinite(Kr))
    kreason = "no translational fluctuation";
  t.set_str("Krot_reason", row, kreason);
  if (!kreason.empty()) miss("K_rot/K_tra", kreason);
  if (res.size() >= 2 && ps.samples > 0) {
    std::vector<double> kz, kk;
    for (std::size_t i = 0; i < res.size(); ++i) {
      const TaskResult l = pooled(i);
      kz.push_back(zic(l.perc));
      kk.push_back(l.Krot_over_Ktra());
    }
    t.set("Z_mean_in_contact_err", row, jackknife_error(kz));
    t.set("Krot_over_Ktra_err", row, jackknife_error(kk));
  }
  std::vector<std::int64_t> pth(ps.theta_hist, ps.theta_hist + kThetaBins);
  std::vector<std::int64_t> pch(ps.contact_angle_hist, ps.contact_angle_hist + kContactAngleBins);
  std::vector<double> vzt(kThetaBins, kNaN);
  for (int k = 0; k < kThetaBins; ++k)
    if (pth[k] > 0) vzt[k] = ps.vz_sum_by_theta_V[k] / static_cast<double>(pth[k]);
  t.set_int_array("theta_perc_hist", row, pth);
  t.set_array("P_theta_perc", row, density_over_sin(pth, 0, 90));
  t.set_array("vz_by_theta_V", row, vzt);
  t.set_int_array("contact_perc_hist", row, pch);
  t.set_array("P_c_perc", row, density_over_sin(pch, 0, 180));
}

// Stopping: the speed of the aligned mean (primary) and the model fit (second).
StoppingSpeedCurve fill_stopping(Table& t, std::size_t row,
                                 const std::vector<const TaskResult*>& res, const IndexParams& p,
                                 bool curves, const Miss& miss) {
  StoppingSpeedCurve sc;
  const StoppingSpeedFit ss = stopping_distance_speed(res, p.stop_speed, curves ? &sc : nullptr);
  t.set("s_d_d_L", row, ss.ok ? ss.s_d_d_L : kNaN);
  t.set("s_d_err_d_L", row, ss.ok ? ss.s_d_err_d_L : kNaN);
  t.set("s_d_first_d_L", row, ss.s_d_first_d_L);
  t.set("s_d_first_err_d_L", row, ss.s_d_first_err_d_L);
  t.set("s_d_v_approach_V", row, ss.v_approach_V);
  t.set("s_d_dt_onset_T", row, ss.dt_onset_T);
  t.set_int("s_d_rods", row, ss.rods);
  t.set_str("s_d_reason", row, ss.ok ? "" : ss.reason);
  if (!ss.ok) miss("s_d", ss.reason);
  const StoppingFit sf = stopping_distance(res, p.stop);
  t.set("s_d_model_d_L", row, sf.ok ? sf.s_d_d_L : kNaN);
  t.set("s_d_model_err_d_L", row, sf.ok ? sf.s_d_err_d_L : kNaN);
  t.set("s_d_model_dt_depart_T", row, sf.dt_depart_T);
  t.set("s_d_model_v_approach_V", row, sf.v_approach_V);
  t.set("s_d_model_fit_from_T", row, sf.fit_from_T);
  t.set("s_d_model_exponent", row, sf.exponent);
  t.set("s_d_model_rms_d_L", row, sf.rms_d_L);
  t.set_str("s_d_model_reason", row, sf.ok ? "" : sf.reason);
  if (!sf.ok) miss("s_d_model", sf.reason);
  return sc;
}

// The curves of a group: N_trap(D)/N, z_bar(tau), the aligned stopping trajectory.
void fill_curves(Table& t, std::size_t row, const Trapping& tr, const ZbarCurve& zc,
                 const StoppingSpeedCurve& sc) {
  const std::vector<double>& trap_d = tr.arrest_d;
  const std::vector<double>& free_d = tr.free_d;
  const TrapLengthFit& lf = tr.lf;
  const std::int64_t N = tr.N;
  const double Nd = static_cast<double>(N);
  const Column* c1 = t.find("trapfrac");
  const std::size_t w1 = c1->width;
  std::vector<double> dd(w1), ff(w1), fm(w1, kNaN);
  std::vector<double> sorted = trap_d;
  for (double& d : sorted) d = std::fmax(d, 0.0);
  std::sort(sorted.begin(), sorted.end());
  const double dmax = sorted.empty() ? 1.0 : std::fmax(sorted.back(), 1e-9);
  for (std::size_t k = 0; k < w1; ++k) {
    dd[k] = dmax * static_cast<double>(k) / static_cast<double>(w1 - 1);
    const auto cnt = std::upper_bound(sorted.begin(), sorted.end(), dd[k]) - sorted.begin();
    ff[k] = N > 0 ? static_cast<double>(cnt) / Nd : kNaN;
    if (lf.ok) fm[k] = trapped_fraction_model(dd[k], lf.lambda_d_L);
  }
  t.set_array("trapfrac_depth_d_L", row, dd);
  t.set_array("trapfrac", row, ff);
  t.set_array("trapfrac_km", row, trapped_fraction_km(trap_d, free_d, dd));
  t.set_array("trapfrac_fit", row, fm);
  const std::size_t w2 = t.find("zbar_d_L")->width;
  const std::size_t every = (zc.tau_T.size() + w2 - 1) / w2;
  t.set_array("zbar_tau_T", row, decimate(zc.tau_T, every));
  t.set_array("zbar_d_L", row, decimate(zc.z_mean_d_L, every));
  t.set_array("zbar_sd_d_L", row, decimate(zc.z_sd_d_L, every));
  t.set_array("zbar_rods", row, decimate(as_double(zc.rods), every));
  const std::size_t w3 = t.find("stop_dt_T")->width;
  const std::size_t ev3 = (sc.dt_T.size() + w3 - 1) / w3;
  t.set_array("stop_dt_T", row, decimate(sc.dt_T, ev3));
  t.set_array("stop_dz_d_L", row, decimate(sc.dz_mean_d_L, ev3));
  t.set_array("stop_sd_d_L", row, decimate(sc.dz_sd_d_L, ev3));
  t.set_array("stop_rods", row, decimate(as_double(sc.rods), ev3));
  t.set_array("stop_speed_V", row, decimate(sc.speed_V, ev3));
}

}  // namespace

std::string key_of(const Group& g, bool with_n) {
  std::string s = "R=" + num(g.R) + " L*=" + num(g.Lstar);
  if (with_n && g.n > 0) s += " n=" + std::to_string(g.n);
  if (g.mu != 0) s += " mu=" + num(g.mu);
  return s;
}

void fill_group_row(Table& t, std::size_t row, const Group& g, bool per_task, bool curves,
                    const IndexParams& p, const std::string& key, std::vector<Unfitted>& unfitted) {
  auto miss = [&](const std::string& what, const std::string& why) {
    unfitted.push_back(Unfitted{t.name, key, what, why});
  };
  std::vector<const TaskResult*> res;
  std::set<long long> rows, seeds, ns;
  double t_end = INFINITY;
  for (const Item* it : g.tasks) {
    res.push_back(it->result);
    rows.insert(it->row);
    seeds.insert(static_cast<long long>(it->result->input.seed));
    ns.insert(it->result->geometry.n);
    t_end = std::fmin(t_end, it->result->input.run.t_end_T);
  }
  if (per_task) {
    t.set_int("row", row, g.tasks.front()->row);
    t.set_str("id", row, g.tasks.front()->id);
    t.set_int("seed", row, static_cast<std::int64_t>(g.tasks.front()->result->input.seed));
  }
  t.set("R", row, g.R);
  t.set("Lstar", row, g.Lstar);
  t.set("mu", row, g.mu);
  t.set("A", row, g.A);
  t.set_int("n", row, ns.size() == 1 ? *ns.begin() : -1);
  t.set_str("n_values", row, join_ints(ns));
  t.set_int("tasks", row, static_cast<std::int64_t>(g.tasks.size()));
  t.set_int("seeds", row, static_cast<std::int64_t>(seeds.size()));
  t.set_str("task_rows", row, join_ints(rows));
  t.set("t_end_T", row, t_end);

  const Trapping tr = fill_trapping(t, row, res, p, miss);
  const ZbarCurve zc = fill_velocity(t, row, g, res, p, curves, miss);
  fill_percolating(t, row, res, miss);
  const StoppingSpeedCurve sc = fill_stopping(t, row, res, p, curves, miss);
  if (curves) fill_curves(t, row, tr, zc, sc);
}

void apply_bed_errors(Table& t, std::size_t row, const Group& g, const IndexParams& p) {
  std::set<long long> beds;
  for (const Item* it : g.tasks) beds.insert(static_cast<long long>(it->result->input.seed));
  const auto pairs = error_columns(t);
  for (const auto& [value, err] : pairs) t.set(err + "_within_bed", row, t.find(err)->f[row]);
  if (beds.size() < 2) {
    t.set_str("errors", row, "within-bed only (one bed)");
    return;
  }
  // The group's quantities again without each bed in turn (no curves, no unfitted list).
  Table scratch;
  add_group_columns(scratch, false, false, p);
  scratch.resize(beds.size());
  std::vector<Unfitted> ignored;
  std::size_t b = 0;
  for (long long bed : beds) {
    Group without = g;
    without.tasks.clear();
    for (const Item* it : g.tasks)
      if (static_cast<long long>(it->result->input.seed) != bed) without.tasks.push_back(it);
    fill_group_row(scratch, b++, without, false, false, p, "", ignored);
  }
  const double B = static_cast<double>(beds.size());
  int widened = 0;
  for (const auto& [value, err] : pairs) {
    const std::vector<double>& loo = scratch.find(value)->f;
    double mean = 0;
    bool all = true;
    for (double x : loo) {
      all = all && std::isfinite(x);
      mean += x / B;
    }
    // A bed without which the quantity cannot be computed leaves only the within-bed error.
    if (!all || !std::isfinite(t.find(value)->f[row])) continue;
    double ss = 0;
    for (double x : loo) ss += (x - mean) * (x - mean);
    const double jack = std::sqrt((B - 1) / B * ss);
    const double within = t.find(err)->f[row];
    if (std::isfinite(within) && jack > within) ++widened;
    t.set(err, row, std::isfinite(within) ? std::fmax(within, jack) : within);
  }
  t.set_str("errors", row,
            "max(within-bed, jackknife over " + std::to_string(beds.size()) + " beds); " +
                std::to_string(widened) + " of " + std::to_string(pairs.size()) +
                " errors widened by the beds");
}

}  // namespace rodperc::index::detail
