"""Stopping (fig06): arrested rods' trajectories, aligned at the arrest, with the stopping
distance from the aligned speed (s_d) and from the model fit (s_d_model)."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .context import Unsupported, figure
from .style import L_DT, L_DZ, L_T, L_Z, fmt, pick


def stopping_model(dt, v, td, k):
    a = np.abs(dt)
    s = v * td / (k + 1)
    return np.where(a >= td, s + v * (a - td), s * (a / td) ** (k + 1))


@figure("fig06_stopping", "stopping: trajectories, aligned at the arrest with 1 sigma band, s_d (speed) and s_d_model (fit)")
def fig_stopping(c):
    c.need_index()
    G = c.G
    cand = np.flatnonzero(G["s_d_rods"] >= 5)
    if len(cand) == 0:
        raise Unsupported("no (R, L*) with at least 5 arrested rods to align")
    ok = [int(g) for g in cand if np.isfinite(G["s_d_d_L"][g]) or np.isfinite(G["s_d_model_d_L"][g])]
    pool = ok if ok else [int(g) for g in cand]
    Rw = c.R_choice or 7
    g = min(pool, key=lambda q: (abs(G["R"][q] - Rw), abs(G["Lstar"][q] - 0.71)))
    R, L = G["R"][g], G["Lstar"][g]
    rows = c.rows_of([g])
    fig, axs = plt.subplots(1, 3, figsize=(9.6, 3.4))
    # (a) selected arrested rods of the first task, each up to 10 T past its arrest (dot: the arrest).
    r0 = rows[0]
    arr = np.flatnonzero(c.s.rods(r0, "arrested") == 1)
    t = c.s.times(r0)
    sel = pick(arr, 8)
    Z = c.s.traj(r0, "z_d_L", sel)
    ta0, da0 = c.s.rods(r0, "arrest_time_T"), c.s.rods(r0, "arrest_depth_d_L")
    tmax = min(t[-1], np.max(ta0[sel]) + 10) if len(sel) else t[-1]
    for k, i in enumerate(sel):
        m = t <= tmax
        ln, = axs[0].plot(t[m], Z[k][m], lw=0.9)
        axs[0].plot(ta0[i], -da0[i], "o", ms=3, color=ln.get_color())
    axs[0].set_xlabel(L_T)
    axs[0].set_ylabel(L_Z)
    axs[0].set_title("(a) selected trapped rods (dot: arrest)", fontsize=8)
    # (b) trajectories aligned at each rod's arrest time and depth (the stop_* curve's alignment).
    dtc, mu, sd = G["stop_dt_T"][g], G["stop_dz_d_L"][g], G["stop_sd_d_L"][g]
    okc = np.isfinite(dtc) & np.isfinite(mu)
    dtc, mu, sd = dtc[okc], mu[okc], sd[okc]
    if len(dtc) == 0:
        plt.close(fig)
        raise Unsupported("no aligned mean trajectory (stop_* curve empty) at R = %s, L* = %s" % (fmt(R), fmt(L)))
    skip = float(c.idx.attrs.get("stop_skip_after_entry_T", 2.0))
    shown = 0
    for r in rows:
        arr_r = np.flatnonzero(c.s.rods(r, "arrested") == 1)
        if shown >= 60 or len(arr_r) == 0:
            continue
        use = pick(arr_r, 60 - shown)
        Zr = c.s.traj(r, "z_d_L", use)
        tt = c.s.times(r)
        te = c.s.rods(r, "entry_time_T")
        ta = c.s.rods(r, "arrest_time_T")
        da = c.s.rods(r, "arrest_depth_d_L")
        for k, i in enumerate(use):
            m = (tt >= te[i] + skip) & (tt - ta[i] >= dtc.min()) & (tt - ta[i] <= dtc.max())
            axs[1].plot(tt[m] - ta[i], Zr[k][m] + da[i], color="0.6", lw=0.4, alpha=0.6)
        shown += len(use)
    for ax in axs[1:]:
        ax.fill_between(dtc, mu - sd, mu + sd, color="red", alpha=0.2, lw=0)
        ax.plot(dtc, mu, "r-", lw=1.4)
        ax.set_xlabel(L_DT)
        ax.set_ylabel(L_DZ)
    extra = "R = %s, L* = %s; %d trapped or caged rods aligned at their arrest" % (fmt(R), fmt(L), G["s_d_rods"][g])
    sdv, sde = G["s_d_d_L"][g], G["s_d_err_d_L"][g]
    smv, sme = G["s_d_model_d_L"][g], G["s_d_model_err_d_L"][g]
    frac = float(c.idx.attrs.get("stop_speed_fraction", 0.85))
    handles = []
    if np.isfinite(smv):
        v, td, k = G["s_d_model_v_approach_V"][g], -G["s_d_model_dt_depart_T"][g], G["s_d_model_exponent"][g]
        xx = np.linspace(max(dtc.min(), -float(c.idx.attrs.get("stop_before_T", 30))), 0, 400)
        for ax in axs[1:]:
            ax.plot(xx, stopping_model(xx, v, td, k), "k--", lw=0.8)
        axs[2].axhline(smv, color="0.35", ls="--", lw=0.9)
        handles.append((Line2D([], [], color="0.35", ls="--", lw=0.9),
                        r"model fit: $s_d^\mathrm{model} = %.2f \pm %.2f\,d_\mathrm{L}$" % (smv, sme)))
        extra += "; dashed: fitted approach-and-deceleration model (second estimate)"
    else:
        extra += "; model fit not computed: " + str(G["s_d_model_reason"][g])
    if np.isfinite(sdv):
        axs[2].axhline(sdv, color="k", ls=":", lw=1.2)
        if np.isfinite(G["s_d_dt_onset_T"][g]):
            axs[2].plot(G["s_d_dt_onset_T"][g], sdv, "ko", ms=3.5)
        handles.insert(0, (Line2D([], [], color="k", ls=":", lw=1.2, marker="o", ms=3.5),
                           r"result: speed $< %s\,v_\mathrm{app}$ up from the arrest: $s_d = %.2f \pm %.2f\,d_\mathrm{L}$"
                           % (fmt(frac, 2), sdv, sde)))
        extra += ("; dotted: the stopping distance s_d (the result), where the aligned mean speed, read from the arrest "
                  "upward, is back at %s of the approach speed (v_app = %.3f)" % (fmt(frac, 2), G["s_d_v_approach_V"][g]))
        sfv = G["s_d_first_d_L"][g] if "s_d_first_d_L" in G else np.nan
        if np.isfinite(sfv) and abs(sfv - sdv) > 0.05:
            extra += ("; the first crossing read from the approach down (the earlier definition) is at %.2f d_L: a dip "
                      "of the noisy mean speed" % sfv)
    else:
        extra += "; s_d not computed: " + str(G["s_d_reason"][g])
    # (c) the last part of the approach: from where the mean is twice the larger estimate above the arrest point
    # (and at least the onset of the speed-based s_d) to the arrest.
    ests = [x for x in (sdv, smv) if np.isfinite(x) and x > 0]
    x0 = -5.0
    if ests:
        above = np.flatnonzero((mu > 2.0 * max(ests)) & (dtc < 0))
        x0 = float(dtc[above[-1]]) if len(above) else float(dtc.min())
        if np.isfinite(sdv) and np.isfinite(G["s_d_dt_onset_T"][g]):
            x0 = min(x0, 1.3 * float(G["s_d_dt_onset_T"][g]))
        x0 = max(x0, float(dtc.min()))
    x0 = min(x0, -1.0)
    x1 = 0.15 * -x0
    win = (dtc >= x0) & (dtc <= x1)
    y1 = max(1.1 * float(np.nanmax(mu[win])) if win.any() else 1.5, 1.3 * max(ests) if ests else 0.0)
    axs[2].set_xlim(x0, x1)
    axs[2].set_ylim(-0.05 * y1, y1)
    axs[1].add_patch(plt.Rectangle((x0, -0.05 * y1), x1 - x0, 1.05 * y1, fill=False, ls="--", lw=0.8))
    if handles:
        axs[2].legend([h for h, _ in handles], [l for _, l in handles], loc="upper left", fontsize=6.5)
    axs[1].set_xlim(dtc.min(), dtc.max())
    axs[1].set_title(r"(b) relative to stopping depth; mean $\pm 1\sigma$", fontsize=8)
    axs[2].set_title("(c) deceleration of the mean trajectory", fontsize=8)
    c.save(fig, "fig06_stopping", rows, extra)
