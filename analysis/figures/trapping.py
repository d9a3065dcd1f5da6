"""Trapping (fig02-fig05): the trapped fraction with depth and lambda(L*), the (L*, R) phase
diagram, and the orientation and contacts of trapped rods."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LinearSegmentedColormap, LogNorm
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter

from .context import Unsupported, figure, group_mask
from .style import L_LAMBDA, L_LSTAR, L_NTRAP, L_PC, L_PR, L_R, L_THETA, L_Z, R_T, colours, fmt, pick


@figure("fig02_trapped_fraction", "N_trap/N vs depth with exponential fits; lambda vs L* with the divergence fit")
def fig_trapfrac(c):
    c.need_index()
    R = c.series_R(c.G["arrested"] >= 5)
    if R is None:
        raise Unsupported("no (R, L*) with at least 5 arrested rods")
    G = c.G
    gs = [int(g) for g in np.flatnonzero(group_mask(c, R) & (G["arrested"] >= 5))]
    gs = sorted(gs, key=lambda g: G["Lstar"][g])
    fig, (ax, ins) = plt.subplots(1, 2, figsize=(8.2, 3.6), gridspec_kw={"width_ratios": [1.6, 1]})
    dmax = 0
    for col, g in zip(colours(len(gs)), gs):
        d, f, fk = G["trapfrac_depth_d_L"][g], G["trapfrac"][g], G["trapfrac_km"][g]
        ok = np.isfinite(d) & np.isfinite(f)
        ax.plot(-d[ok][::2], f[ok][::2], "o", ms=2.2, color=col, label=r"$L_*=%s$" % fmt(G["Lstar"][g]))
        ax.plot(-d[ok], fk[ok], "--", lw=0.7, color=col)
        lam = G["lambda_d_L"][g]
        if np.isfinite(lam):
            zz = np.linspace(0, -d[ok].max(), 200)
            ax.plot(zz, 1 - np.exp(zz / lam), "-", lw=1.1, color=col)
        dmax = max(dmax, d[ok].max())
    ax.set_xlim(0, -dmax * 1.02)  # depth grows to the right
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(L_Z)
    ax.set_ylabel(L_NTRAP)
    ax.legend(loc="lower right", title="R = %s" % fmt(R), ncol=1 if len(gs) < 6 else 2)
    ax.set_title(r"(a) points: $N^\mathrm{trap}/N$; dashed: free rods censored; solid: fits", fontsize=8)
    lam_ok = [g for g in gs if np.isfinite(G["lambda_d_L"][g])]
    extra = ("fraction of trapped rods N_trap/N vs depth: rods trapped or caged, each at its arrest depth; solid: fits to "
             "N_trap/N = 1 - exp(z/lambda), rods still free censored at their final depth (docs/index.md)")
    if lam_ok:
        L = G["Lstar"][lam_ok]
        ins.errorbar(L, G["lambda_d_L"][lam_ok], yerr=G["lambda_err_d_L"][lam_ok], fmt="o", ms=4, color="k", lw=0.8,
                     capsize=2)
        k = np.flatnonzero(np.isclose(c.CR.get("R", np.array([])), R))
        if len(k) and np.isfinite(c.CR["Lstar_c"][k[0]]):
            Lc, cc = c.CR["Lstar_c"][k[0]], c.CR["c"][k[0]]
            xx = np.linspace(Lc + 0.15 * (L.min() - Lc), L.max() * 1.03, 200)
            ins.plot(xx, cc / (xx - Lc), "r-", lw=1)
            ins.axvline(Lc, color="r", ls=":", lw=0.8)
            ins.text(0.97, 0.95, r"$\lambda/d_\mathrm{L} = c/(L_* - L_*^c)$" "\n" r"$L_*^c = %.3f \pm %.3f$" "\n"
                     r"$c = %.2f \pm %.2f$" % (Lc, c.CR["Lstar_c_err"][k[0]], cc, c.CR["c_err"][k[0]]),
                     transform=ins.transAxes, ha="right", va="top", fontsize=7)
        else:
            reason = c.CR["reason"][k[0]] if len(k) else "no critical fit"
            extra += "; no divergence fit: " + str(reason)
        ymax = np.nanmax(G["lambda_d_L"][lam_ok] + G["lambda_err_d_L"][lam_ok])
        ins.set_ylim(0, ymax * 1.15)
    else:
        ins.text(0.5, 0.5, "no lambda fit", transform=ins.transAxes, ha="center")
        extra += "; no lambda fit: " + str(G["lambda_reason"][gs[0]])
    ins.set_xlabel(L_LSTAR)
    ins.set_ylabel(L_LAMBDA)
    ins.set_title(r"(b) penetration length $\lambda/d_\mathrm{L}$ vs $L_*$ (the paper's inset)", fontsize=8)
    c.save(fig, "fig02_trapped_fraction", c.rows_of(gs), extra)


@figure("fig03_phase_diagram", "(L*, R) phase diagram: passing, trapping (lambda shaded) and undecided, L* = 1/R, R_t, L*_c(R)")
def fig_phase(c):
    c.need_index()
    G = c.G
    if len(G["R"]) < 2:
        raise Unsupported("needs at least two (R, L*) groups")
    fig, ax = plt.subplots(figsize=(4.8, 5.0))
    reg = np.asarray(G["passing"])  # 1 passing, 0 trapping, -1 undecided (the index's rule, docs/index.md)
    passing, trapping, undecided = reg == 1, reg == 0, reg == -1
    lam = G["lambda_d_L"]
    m = float(c.idx.attrs.get("regime_depth_multiple", 10))
    handles = []
    if passing.any():
        h, = ax.plot(G["R"][passing], G["Lstar"][passing], "v", mfc="none", mec="k", ms=6, ls="none")
        handles.append((h, "passing (continuous percolation)"))
    tr = trapping & np.isfinite(lam)
    if tr.any():
        vmin, vmax = max(np.nanmin(lam[tr]), 1e-2), np.nanmax(lam[tr])
        vmax = max(vmax, vmin * 1.01)
        # Grayscale from light grey (short lambda) to black (long: towards the divergence), never white, so that a
        # trapping circle is not mistaken for an open symbol.
        greys = LinearSegmentedColormap.from_list("greys", [plt.get_cmap("Greys")(x) for x in np.linspace(0.2, 1, 64)])
        sc = ax.scatter(G["R"][tr], G["Lstar"][tr], c=lam[tr], cmap=greys, norm=LogNorm(vmin, vmax),
                        edgecolors="k", s=45, zorder=3)
        handles.append((Line2D([], [], marker="o", ls="none", ms=7, mfc="0.55", mec="k"),
                        r"trapping ($\lambda/d_\mathrm{L}$ in grayscale)"))
        cb = fig.colorbar(sc, ax=ax)
        cb.set_label(L_LAMBDA)
        cb.ax.yaxis.set_minor_formatter(NullFormatter())
        ticks = [t for t in (0.2, 0.5, 1, 2, 3, 5, 7, 10, 20, 30, 50, 70, 100, 200, 500, 1000) if vmin <= t <= vmax]
        if ticks:
            cb.set_ticks(ticks)
            cb.set_ticklabels([fmt(t) for t in ticks])
    nofit = trapping & ~np.isfinite(lam)
    if nofit.any():
        h, = ax.plot(G["R"][nofit], G["Lstar"][nofit], "o", mfc="none", mec="0.4", ms=6, ls="none")
        handles.append((h, r"trapping, $\lambda$ not fitted"))
    if undecided.any():
        h, = ax.plot(G["R"][undecided], G["Lstar"][undecided], "D", mfc="none", mec="tab:orange", mew=1.2, ms=5.5,
                     ls="none", zorder=4)
        handles.append((h, "undecided (too few rods or too short a run)"))
    # The paper's rule beside the index's: a small dot where no rod arrested in the run (stores indexed before the
    # column existed have none).
    paper = np.asarray(G["passing_paper"]) == 1 if "passing_paper" in G else np.zeros(len(reg), bool)
    if paper.any():
        h, = ax.plot(G["R"][paper], G["Lstar"][paper], ".", color="tab:blue", ms=3.5, ls="none", zorder=5)
        handles.append((h, "no rod arrested (the paper's passing rule)"))
    Rmin, Rmax = G["R"].min(), G["R"].max()
    rr = np.linspace(min(Rmin, R_T) * 0.95, Rmax * 1.05, 200)
    h, = ax.plot(rr, 1 / rr, "k-", lw=1)
    handles.append((h, r"spherical limit $L_* = R^{-1}$"))
    h = ax.axvline(R_T, color="k", ls="--", lw=0.8)
    handles.append((h, r"$R_t = %.3f$" % R_T))
    if len(c.CR.get("R", [])):
        ok = np.isfinite(c.CR["Lstar_c"])
        if ok.any():
            h = ax.errorbar(c.CR["R"][ok], c.CR["Lstar_c"][ok], yerr=c.CR["Lstar_c_err"][ok], fmt="r-", lw=1.2,
                            capsize=2)
            handles.append((h, r"critical trapping length $L_*^c(R)$ (fit)"))
        okp = np.isfinite(c.CR["Lstar_c_paper"]) if "Lstar_c_paper" in c.CR else np.zeros(len(ok), bool)
        if okp.any():
            h = ax.errorbar(c.CR["R"][okp], c.CR["Lstar_c_paper"][okp], yerr=c.CR["Lstar_c_paper_err"][okp],
                            fmt="b--", lw=1.0, capsize=2)
            handles.append((h, r"$L_*^c(R)$ the paper's way (its estimator and grid)"))
    ax.set_xlabel(L_R)
    ax.set_ylabel(L_LSTAR)
    ax.set_ylim(0, max(1.05, G["Lstar"].max() * 1.05))
    ax.legend([h for h, _ in handles], [l for _, l in handles], loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2,
              fontsize=6.5)
    n_crit = int(np.sum(np.isfinite(c.CR.get("Lstar_c", np.array([])))))
    c.save(fig, "fig03_phase_diagram", c.rows_of(range(len(G["R"]))),
           "%d passing, %d trapping, %d undecided (R, L*): passing when the exact 95%% interval of lambda lies above "
           "%s x the depth percolated, trapping when below, else undecided (docs/index.md); %d with no rod arrested (the "
           "paper's rule); L*_c fitted at %d R over the trapping and undecided points"
           % (passing.sum(), trapping.sum(), undecided.sum(), fmt(m), int(paper.sum()), n_crit))


def _trap_density(c, key, lo, hi, fid, xlabel, ylabel, what, count, note):
    """`count`: the column counting the rods of the distribution (`arrested` for the orientation,
    `trapped` for the contacts: the store keeps contact angles only at the detector's trap)."""
    c.need_index()
    G, TT = c.G, c.TT
    R = c.series_R(G[count] >= 20)
    if R is None:
        raise Unsupported("no (R, L*) with at least 20 %s rods" % count)
    gs = sorted([int(g) for g in np.flatnonzero(group_mask(c, R) & (G[count] >= 20))], key=lambda g: G["Lstar"][g])
    gs = pick(gs, 5)
    fig, ax = plt.subplots(figsize=(4.4, 3.3))
    P = G[key]
    nb = P.shape[1]
    th = lo + (np.arange(nb) + 0.5) * (hi - lo) / nb
    for col, g in zip(colours(len(gs)), gs):
        ax.plot(th, P[g], "-o", ms=2.5, lw=1, color=col, label=r"$L_*=%s$ (%d rods)" % (fmt(G["Lstar"][g]), G[count][g]))
        # Seed-to-seed standard deviation from the per-task table, every third bin.
        m = np.isclose(TT["R"], R) & np.isclose(TT["Lstar"], G["Lstar"][g]) & (TT[count] >= 10)
        if m.sum() >= 2:
            sd = np.nanstd(TT[key][m], axis=0, ddof=1)
            sel = np.arange(1, nb, 3)
            ax.errorbar(th[sel], P[g][sel], yerr=sd[sel], fmt="none", ecolor=col, lw=0.8, capsize=2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(lo, hi)
    ax.set_ylim(0, None)
    ax.legend(title="R = %s, %s" % (fmt(R), what))
    c.save(fig, fid, c.rows_of(gs), note + "; error bars: standard deviation over seeds (tasks with >= 10 %s rods)" % count)


@figure("fig04_trapped_orientation", "P_r(theta)/sin(theta) of trapped rods")
def fig_trap_orient(c):
    _trap_density(c, "P_theta_trap", 0, 90, "fig04_trapped_orientation", L_THETA, L_PR, "trapped rods", "arrested",
                  "scaled polar density of trapped rod orientation: rods trapped (at the trap) or caged (at the end of "
                  "the run)")


@figure("fig05_trapped_contacts", "P_c(theta)/sin(theta) of trapped rods' contacts")
def fig_trap_contacts(c):
    _trap_density(c, "P_c_trap", 0, 180, "fig05_trapped_contacts", r"contact polar angle $\theta$ (deg)", L_PC,
                  "trapped rods", "trapped",
                  "scaled polar density of contact location between trapped rods and bed spheres: rods trapped by the "
                  "detector, contacts at the trap (caged rods' contact angles are not stored)")
