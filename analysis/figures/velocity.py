"""Percolation velocity (fig07-fig12): z_bar(t) and its slope v_p, v_p against n, A and L*
(raw and collapsed by sqrt(R - R_p)), and K_rot/K_tra."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .context import Unsupported, figure, group_mask, lstar_label
from .style import L_A, L_K, L_LAMBDA, L_LSTAR, L_T, L_VP, L_VPC, L_ZBAR, colours, errorbars_per_R, fmt, pick


@figure("fig07_zbar", "z_bar vs t per L* with the fitted slopes v_p")
def fig_zbar(c):
    c.need_index()
    G = c.G
    R = c.series_R(np.isfinite(G["vp_V"]))
    if R is None:
        raise Unsupported("no (R, L*) with a percolation velocity: " + "; ".join(sorted(set(map(str, G["vp_reason"])))))
    gs = sorted([int(g) for g in np.flatnonzero(group_mask(c, R, vp=True))], key=lambda g: G["Lstar"][g])
    fig, ax = plt.subplots(figsize=(4.6, 3.6))
    for col, g in zip(colours(len(gs)), gs):
        tau, z, sd = G["zbar_tau_T"][g], G["zbar_d_L"][g], G["zbar_sd_d_L"][g]
        ok = np.isfinite(tau) & np.isfinite(z)
        ax.plot(tau[ok], z[ok], "-", lw=1.1, color=col, label=lstar_label(c, g) + r", $\tilde v_p = %.3f$" % G["vp_V"][g])
        e = np.flatnonzero(ok)[::max(1, ok.sum() // 6)]
        ax.errorbar(tau[e], z[e], yerr=sd[e], fmt="none", ecolor=col, lw=0.6, capsize=1.5)
        a, b = G["vp_tau_first_T"][g], G["vp_tau_last_T"][g]
        xx = np.linspace(a, b, 2)
        ax.plot(xx, G["vp_intercept_d_L"][g] - G["vp_V"][g] * xx, "k:", lw=0.7)
    ax.set_xlabel(L_T + r" (since entry)")
    ax.set_ylabel(L_ZBAR)
    ax.legend(title="R = %s" % fmt(R), fontsize=6)
    frac = float(c.idx.attrs.get("vp_min_rod_fraction", 0.1))
    c.save(fig, "fig07_zbar", c.rows_of(gs),
           "average rod displacement z_bar of the rods still percolating (each from its entry until its arrest) vs time "
           "since entry; dotted: fitted lines, slope -v_p, over the bins holding >= max(3, %s%% of the entered rods); "
           "error bars: standard deviation over rods" % fmt(100 * frac))


@figure("fig08_vp_vs_n", "v_p vs the number of constituent spheres n")
def fig_vp_n(c):
    c.need_index()
    GN = c.GN
    keys = {}
    for i in range(len(GN["R"])):
        if np.isfinite(GN["vp_V"][i]):
            keys.setdefault((float(GN["R"][i]), float(GN["Lstar"][i])), []).append(i)
    keys = {k: v for k, v in keys.items() if len(set(int(GN["n"][i]) for i in v)) >= 2}
    if not keys:
        raise Unsupported("no (R, L*) with tasks at two or more n (the tasks use one n per (R, L*); "
                          "sweeps/n_independence.json has an n series)")
    has_lam = any(np.isfinite(GN["lambda_d_L"][i]) for v in keys.values() for i in v)
    fig, axs = plt.subplots(1, 2 if has_lam else 1, figsize=(7.8 if has_lam else 4.2, 3.3), squeeze=False)
    rows = []
    for col, (k, v) in zip(colours(len(keys)), sorted(keys.items())):
        v = sorted(v, key=lambda i: GN["n"][i])
        n = GN["n"][v]
        axs[0][0].errorbar(n, GN["vp_V"][v], yerr=GN["vp_err_V"][v], fmt="o-", ms=4, color=col, capsize=2,
                           label=r"$R = %s$, $L_* = %s$" % (fmt(k[0]), fmt(k[1])))
        lam_ok = np.isfinite(GN["lambda_d_L"][v])
        if has_lam and lam_ok.any():
            axs[0][1].errorbar(n[lam_ok], GN["lambda_d_L"][v][lam_ok], yerr=GN["lambda_err_d_L"][v][lam_ok], fmt="s-",
                               ms=4, color=col, capsize=2)
        for i in v:
            rows += [int(x) for x in str(GN["task_rows"][i]).split(";") if x]
    axs[0][0].set_xlabel(r"$n$")
    axs[0][0].set_ylabel(L_VP)
    axs[0][0].set_ylim(0, None)
    axs[0][0].legend()
    if has_lam:
        axs[0][1].set_xlabel(r"$n$")
        axs[0][1].set_ylabel(L_LAMBDA)
    c.save(fig, "fig08_vp_vs_n", rows)


def _vp_vs(c, xkey, xlabel, fid):
    c.need_index()
    G = c.G
    m = np.isfinite(G["vp_V"])
    if m.sum() < 2:
        raise Unsupported("fewer than two (R, L*) with a percolation velocity")
    Rs = np.unique(G["R"][m])
    fig, axs = plt.subplots(1, 2, figsize=(8.4, 3.4))
    for col, R in zip(colours(len(Rs)), Rs):
        gs = sorted(np.flatnonzero(m & np.isclose(G["R"], R)), key=lambda g: G[xkey][g])
        x = G[xkey][gs]
        v, e = G["vp_V"][gs], G["vp_err_V"][gs]
        passing = G["passing"][gs] == 1  # the index's regime; trapping and undecided are filled
        axs[0].plot(x, v, "-", color=col, lw=0.8)
        axs[0].errorbar(x[passing], v[passing], yerr=e[passing], fmt="o", mfc="none", mec=col, ecolor=col, ms=5,
                        capsize=2, label=r"$R = %s$" % fmt(R))
        axs[0].errorbar(x[~passing], v[~passing], yerr=e[~passing], fmt="o", color=col, ms=5, capsize=2)
        if R > c.R_p:
            vc, ec = G["vp_collapsed"][gs], G["vp_collapsed_err"][gs]
            axs[1].errorbar(x, vc, yerr=ec, fmt="o-", mfc="none", color=col, ms=5, lw=0.8, capsize=2,
                            label=r"$R = %s$" % fmt(R))
    axs[0].set_xlabel(xlabel)
    axs[0].set_ylabel(L_VP)
    axs[0].set_ylim(0, None)
    handles, labels = axs[0].get_legend_handles_labels()
    handles += [Line2D([], [], marker="o", ls="none", mfc="none", mec="k"), Line2D([], [], marker="o", ls="none", color="k")]
    labels += ["passing (never trapped)", "trapping or undecided (rods until their arrest)"]
    axs[0].legend(handles, labels, fontsize=6)
    axs[0].set_title("(a)", fontsize=8)
    axs[1].set_xlabel(xlabel)
    axs[1].set_ylabel(L_VPC)
    axs[1].set_ylim(0, None)
    axs[1].legend(fontsize=6)
    axs[1].set_title(r"(b) $R_p = %s$" % fmt(c.R_p), fontsize=8)
    c.save(fig, fid, c.rows_of(np.flatnonzero(m)),
           "(a) open symbols: passing, where rods are never trapped; filled symbols: v_p measured up to the point "
           "where rods are trapped (arrested), trapping or undecided; (b) open symbols for all cases, R <= R_p left out")


@figure("fig09_vp_vs_A", "v_p vs A per R, raw and collapsed by sqrt(R - R_p)")
def fig_vp_A(c):
    _vp_vs(c, "A", L_A, "fig09_vp_vs_A")


@figure("fig10_vp_vs_Lstar", "v_p vs L* per R, raw and collapsed by sqrt(R - R_p)")
def fig_vp_L(c):
    _vp_vs(c, "Lstar", L_LSTAR, "fig10_vp_vs_Lstar")


@figure("fig11_vp_vs_A_fixed_Lstar", "v_p vs A at fixed L*")
def fig_vp_A_fixed(c):
    c.need_index()
    G = c.G
    m = np.isfinite(G["vp_V"])
    Ls = [L for L in np.unique(np.round(G["Lstar"][m], 9)) if len(np.unique(G["R"][m & np.isclose(G["Lstar"], L)])) >= 2]
    if not Ls:
        raise Unsupported("no L* with a percolation velocity at two or more R")
    Ls = pick(Ls, 5)
    fig, ax = plt.subplots(figsize=(4.4, 3.4))
    rows = []
    for col, L in zip(colours(len(Ls)), Ls):
        gs = sorted(np.flatnonzero(m & np.isclose(G["Lstar"], L)), key=lambda g: G["A"][g])
        ax.errorbar(G["A"][gs], G["vp_V"][gs], yerr=G["vp_err_V"][gs], fmt="o-", ms=4, color=col, capsize=2,
                    label=r"$L_* = %s$" % fmt(L))
        for g in gs:
            ax.annotate(r"$R=%s$" % fmt(G["R"][g]), (G["A"][g], G["vp_V"][g]), fontsize=5, xytext=(2, 3),
                        textcoords="offset points")
        rows += c.rows_of(gs)
    ax.set_xlabel(L_A)
    ax.set_ylabel(L_VP)
    ax.set_ylim(0, None)
    ax.legend()
    c.save(fig, "fig11_vp_vs_A_fixed_Lstar", rows, "R = A/L* along each curve")


@figure("fig12_Krot_Ktra", "K_rot/K_tra vs L* per R")
def fig_K(c):
    c.need_index()
    G = c.G
    m = np.isfinite(G["Krot_over_Ktra"]) & (G["n"] != 1)
    if not m.any():
        raise Unsupported("no rod (n >= 2) with percolating samples")
    fig, ax = plt.subplots(figsize=(4.4, 3.4))
    errorbars_per_R(ax, G, m, "Krot_over_Ktra")
    ax.axhline(0.5, color="red", lw=1)
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_K)
    ax.set_ylim(0, None)
    ax.legend()
    c.save(fig, "fig12_Krot_Ktra", c.rows_of(np.flatnonzero(m)),
           "rods only (a frictionless sphere never spins: K_rot = 0); error bars: jackknife over seeds")
