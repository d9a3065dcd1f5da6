"""Orientation and contacts (fig13-fig16, figS1): the orientation and contact number of
percolating rods, their contact points and contact angles, and the contacts of trapped rods."""

import matplotlib.pyplot as plt
import numpy as np

from .context import Unsupported, figure, lstar_label
from .style import L_LSTAR, L_PC, L_PR, L_THETA, L_VZ, L_Zm, colours, errorbars_per_R, fmt, pick


@figure("fig13_orientation_percolating", "P_r(theta)/sin(theta) and v_z(theta) of percolating rods")
def fig_orient_perc(c):
    c.need_index()
    G = c.G
    ok = (G["perc_samples"] > 0) & (G["n"] != 1)
    R = c.series_R(ok)
    if R is None:
        raise Unsupported("no rod (n >= 2) with percolating samples")
    gs = pick(sorted(np.flatnonzero(ok & np.isclose(G["R"], R)), key=lambda g: G["Lstar"][g]), 6)
    fig, axs = plt.subplots(1, 2, figsize=(8.2, 3.3))
    th = (np.arange(G["P_theta_perc"].shape[1]) + 0.5) * 90 / G["P_theta_perc"].shape[1]
    for col, g in zip(colours(len(gs)), gs):
        axs[0].plot(th, G["P_theta_perc"][g], "-o", ms=2.5, lw=1, color=col, label=lstar_label(c, g))
        axs[1].plot(th, G["vz_by_theta_V"][g], "-o", ms=2.5, lw=1, color=col)
    axs[0].axhline(1, color="0.6", ls=":", lw=0.8)
    axs[0].set_xlabel(L_THETA)
    axs[0].set_ylabel(L_PR)
    axs[0].set_ylim(0, None)
    axs[0].legend(title="R = %s" % fmt(R))
    axs[0].set_title("(a)", fontsize=8)
    axs[1].set_xlabel(L_THETA)
    axs[1].set_ylabel(L_VZ)
    axs[1].set_title("(b)", fontsize=8)
    c.save(fig, "fig13_orientation_percolating", c.rows_of(gs), "dotted: isotropic")


@figure("fig14_Z_vs_Lstar", "<Z> of percolating rods vs L* per R")
def fig_Z(c):
    c.need_index()
    G = c.G
    m = np.isfinite(G["Z_mean_in_contact"])
    if not m.any():
        raise Unsupported("no percolating sample in contact")
    fig, ax = plt.subplots(figsize=(4.4, 3.4))
    errorbars_per_R(ax, G, m, "Z_mean_in_contact")
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_Zm)
    ax.legend()
    c.save(fig, "fig14_Z_vs_Lstar", c.rows_of(np.flatnonzero(m)),
           "<Z> = Z_sum / samples in contact (the paper's); error bars: jackknife over seeds")


@figure("fig15_contact_map", "contact points of percolating rods on a bed sphere")
def fig_contact_map(c):
    c.need_index()
    G = c.G
    cnt = np.zeros(len(G["R"]), int)
    for g in range(len(G["R"])):
        cnt[g] = sum(int(c.s.tasks["contact_count"][r]) for r in c.rows_of([g]))
    R = c.series_R(cnt >= 50)
    if R is None:
        raise Unsupported("no (R, L*) with at least 50 sampled contact points")
    gs = pick(sorted(np.flatnonzero((cnt >= 50) & np.isclose(G["R"], R)), key=lambda g: G["Lstar"][g]), 5)
    n_show = int(min(1500, min(cnt[g] for g in gs)))
    fig, axs = plt.subplots(1, len(gs), figsize=(1.9 * len(gs) + 0.4, 2.3), squeeze=False)
    tilt = np.radians(20)
    rng = np.random.default_rng(1)
    for ax, g in zip(axs[0], gs):
        P = np.vstack([c.s.contacts(r) for r in c.rows_of([g])]).astype(float)
        P = P[np.all(np.isfinite(P), axis=1)]
        P = P[rng.choice(len(P), n_show, replace=False)]
        # View from -y, tilted by 20 degrees about x: (x, y, z) -> screen (x, z'), depth y'.
        y2 = P[:, 1] * np.cos(tilt) - P[:, 2] * np.sin(tilt)
        z2 = P[:, 1] * np.sin(tilt) + P[:, 2] * np.cos(tilt)
        front = y2 < 0
        ax.add_patch(plt.Circle((0, 0), 1, fc="0.93", ec="0.5", lw=0.6))
        ax.scatter(P[front, 0], z2[front], s=2, c="navy", alpha=0.25, lw=0)
        ph = np.linspace(0, 2 * np.pi, 200)
        ex, ey = np.cos(ph), np.sin(ph)
        ez = ey * np.sin(tilt)
        fr = (ey * np.cos(tilt)) < 0
        ax.plot(np.where(fr, ex, np.nan), np.where(fr, ez, np.nan), "r-", lw=0.9)
        ax.plot(np.where(~fr, ex, np.nan), np.where(~fr, ez, np.nan), "r:", lw=0.6)
        ax.annotate("", (0, 1.35 * np.cos(tilt)), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="red"))
        ax.set_xlim(-1.15, 1.15)
        ax.set_ylim(-1.15, 1.45)
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title(r"$L_* = %s$" % fmt(G["Lstar"][g]), fontsize=8)
    c.save(fig, "fig15_contact_map", c.rows_of(gs), "R = %s; %d sampled contacts per panel (front hemisphere shown)"
           % (fmt(R), n_show))


@figure("fig16_contact_angle_percolating", "P_c(theta)/sin(theta) of percolating rods' contacts")
def fig_contact_angle(c):
    c.need_index()
    G = c.G
    ok = np.array([np.nansum(h) > 0 for h in G["contact_perc_hist"]])
    R = c.series_R(ok)
    if R is None:
        raise Unsupported("no contact of a percolating rod")
    gs = pick(sorted(np.flatnonzero(ok & np.isclose(G["R"], R)), key=lambda g: G["Lstar"][g]), 6)
    fig, ax = plt.subplots(figsize=(4.4, 3.3))
    nb = G["P_c_perc"].shape[1]
    th = (np.arange(nb) + 0.5) * 180 / nb
    for col, g in zip(colours(len(gs)), gs):
        ax.plot(th, G["P_c_perc"][g], "-o", ms=2.5, lw=1, color=col, label=lstar_label(c, g))
    ax.axhline(0.5, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel(r"contact polar angle $\theta$ (deg)")
    ax.set_ylabel(L_PC)
    ax.set_xlim(0, 180)
    ax.set_ylim(0, None)
    ax.legend(title="R = %s" % fmt(R))
    c.save(fig, "fig16_contact_angle_percolating", c.rows_of(gs), "dotted: isotropic (1/2)")


@figure("figS1_trapped_Z", "contact number Z and distinct bed spheres of trapped rods")
def fig_trapped_Z(c):
    c.need_index()
    G = c.G
    gs = sorted(np.flatnonzero(G["arrested"] > 0), key=lambda g: (G["R"][g], G["Lstar"][g]))
    if not gs:
        raise Unsupported("no rod trapped or caged")
    gs = pick(gs, 10)
    fig, axs = plt.subplots(1, 2, figsize=(8.2, 3.2))
    w = 0.8 / len(gs)
    for j, (col, g) in enumerate(zip(colours(len(gs)), gs)):
        for ax, key in zip(axs, ("Z_trap_hist", "distinct_trap_hist")):
            h = G[key][g].astype(float)
            ax.bar(np.arange(len(h)) - 0.4 + (j + 0.5) * w, h / max(h.sum(), 1), width=w, color=col,
                   label=r"$R=%s$, $L_*=%s$" % (fmt(G["R"][g]), fmt(G["Lstar"][g])))
    axs[0].set_xlabel(r"contacts at rest $Z$")
    axs[1].set_xlabel("distinct bed spheres touched")
    for ax in axs:
        ax.set_ylabel("fraction of trapped rods (trapped or caged)")
        ax.set_xlim(-0.6, 8.6)
    axs[0].legend(fontsize=5.5)
    c.save(fig, "figS1_trapped_Z", c.rows_of(gs), "arrested rods: detector-trapped at the trap, caged at the end of "
           "the run; the paper: Z = 5 for every trapped rod, mostly 4 distinct spheres")
