"""Section 2 of the paper, the bed and the rods (fig01a-d): the pore throat, the bed with the
rods at t = 0, g(r) of the beds, the rods drawn to scale."""
import os

import matplotlib.pyplot as plt
import numpy as np

from .context import Unsupported, figure
from .style import R_T, fmt, pick


@figure("fig01a_pore_throat", "the pore throat of three touching bed spheres (R_t)")
def fig_pore(c):
    fig, ax = plt.subplots(figsize=(3.4, 3.2))
    cen = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    for x, y in cen:
        ax.add_patch(plt.Circle((x, y), 0.5, fc=(0.9, 0.35, 0.3, 0.5), ec="darkred"))
    m = cen.mean(axis=0)
    dt = 2 / np.sqrt(3) - 1
    ax.add_patch(plt.Circle(m, dt / 2, fc=(0.2, 0.4, 0.9, 0.7), ec="navy"))
    ax.annotate(r"$d_t = (2/\sqrt{3}-1)\,d_\mathrm{L}$", m, xytext=(0.5, -0.85), ha="center",
                arrowprops=dict(arrowstyle="->"))
    ax.text(0.5, 1.45, r"$R_t = d_\mathrm{L}/d_t = \sqrt{3}/(2-\sqrt{3}) = %.3f$" % R_T, ha="center")
    ax.set_xlim(-0.7, 1.7)
    ax.set_ylim(-1.0, 1.6)
    ax.set_aspect("equal")
    ax.axis("off")
    c.save(fig, "fig01a_pore_throat", [], "geometry only")


@figure("fig01b_bed", "the bed with the rods above it at t = 0")
def fig_bed(c):
    import render_bed
    rp = render_bed.find_rodperc(c.rodperc)
    if rp is None:
        raise Unsupported("needs `rodperc export` for the rods' initial x, y and azimuth (rodperc binary not found: "
                          "pass --rodperc BIN or set RODPERC_BIN)")
    done = np.flatnonzero(c.s.done)
    if len(done) == 0:
        raise Unsupported("no finished task")
    t = c.s.tasks
    # A rod-like task of the series R, L* nearest 0.43.
    score = np.abs(t["R"][done] - (c.R_choice or 7)) + np.abs(t["Lstar"][done] - 0.43)
    row = int(done[int(np.argmin(score))])
    out = os.path.join(c.out, "fig01b_bed")
    cap = c.caption([row], "rods at their initial positions (exact at t = 0)")
    for ext in ("png", "pdf"):
        render_bed.render_store(c.s.path, out + "." + ext, task=row, rodperc=rp, caption=cap)
    c.written.append(("fig01b_bed", [out + ".png", out + ".pdf"]))


@figure("fig01c_g_of_r", "radial distribution function g(r) of the bed")
def fig_gr(c):
    fig, ax = plt.subplots(figsize=(4.2, 3.2))
    n = 0
    ids = c.s.bed_ids()
    for k, bid in enumerate(ids[:6]):
        b = c.s.bed(bid)
        if "g_r" not in b or b["completion"][0] == 0:
            continue
        r, g = b["g_r_centres_d_L"][()], b["g_r"][()]
        if not np.any(g > 0):
            continue
        ax.plot(r, g, lw=1, label="bed %s (seed %s)" % (bid[:8], b.attrs.get("protocol_seed", "?")))
        n += 1
    if n == 0:
        plt.close(fig)
        raise Unsupported("no bed with its statistics in the store")
    for x, col in ((1.0, "k"), (np.sqrt(3), "purple"), (2.0, "green")):
        ax.annotate("", (x, ax.get_ylim()[1] * 0.55), xytext=(x, ax.get_ylim()[1] * 0.75),
                    arrowprops=dict(arrowstyle="->", color=col))
    ax.axhline(1, color="0.6", lw=0.7, ls=":")
    ax.set_xlabel(r"$r/d_\mathrm{L}$")
    ax.set_ylabel(r"$g(r)$")
    ax.set_xlim(0, None)
    ax.legend()
    rows = [i for i in range(c.s.n_tasks)]
    c.save(fig, "fig01c_g_of_r", rows, "%d bed%s" % (n, "" if n == 1 else "s"))


@figure("fig01d_rods", "rod geometries of the store's tasks")
def fig_rods(c):
    t = c.s.tasks
    keys = sorted(set((float(t["R"][i]), float(t["A"][i]), int(t["n"][i])) for i in range(c.s.n_tasks)))
    keys = [k for k in keys if k[2] >= 1]
    if not keys:
        raise Unsupported("no task")
    keys = pick(keys, 8)
    fig, ax = plt.subplots(figsize=(5.2, 0.55 * len(keys) + 1.0))
    for j, (R, A, n) in enumerate(keys):
        dS = 1.0 / R
        delta = dS * (n - A) / (n - 1) if n > 1 else 0.0
        y = -j * 1.1
        for k in range(n):
            x = (k - (n - 1) / 2) * (dS - delta)
            ax.add_patch(plt.Circle((x, y), dS / 2, fc=(0.2, 0.4, 0.85, 0.55), ec="navy", lw=0.5))
        ax.text(0.75, y, r"$R=%s$, $A=%s$, $L_*=%s$, $n=%d$, $\delta/d_\mathrm{S}=%s$" % (
            fmt(R), fmt(A), fmt(A / R), n, fmt(delta / dS, 2)), va="center", fontsize=8)
    ax.add_patch(plt.Circle((-1.1, 0), 0.5, fc="0.85", ec="0.4"))
    ax.text(-1.1, -0.75, r"$d_\mathrm{L}$", ha="center", fontsize=7)
    ax.set_xlim(-1.7, 3.2)
    ax.set_ylim(-1.1 * len(keys) + 0.4, 0.7)
    ax.set_aspect("equal")
    ax.axis("off")
    rows = [i for i in range(c.s.n_tasks) if (float(t["R"][i]), float(t["A"][i]), int(t["n"][i])) in keys]
    c.save(fig, "fig01d_rods", rows, "rods drawn to scale with a bed sphere")
