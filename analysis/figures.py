#!/usr/bin/python3
"""Every figure of the paper that a rodperc store supports, as PNG and PDF.

    /usr/bin/python3 analysis/figures.py STORE --out DIR [--R R] [--rodperc BIN]

Reads the store (docs/store_layout.md) and its /index (docs/index.md; run `rodperc index STORE`
first: the fits, pooled tables and curves come from there). Each figure gets a caption line
naming the store, the tasks it shows and their number of rods. Figures the store cannot support
are listed on stdout and in DIR/unsupported.txt with the reason; DIR/figures.txt lists the ones
written. Python 3 with numpy, scipy, matplotlib (Agg) and h5py only.

Figures (file names; the paper's figure in brackets):
  fig01a_pore_throat [1a], fig01b_bed [1b], fig01c_g_of_r [1c], fig01d_rods [1d],
  fig02_trapped_fraction [2], fig03_phase_diagram [3], fig04_trapped_orientation [4],
  fig05_trapped_contacts [5], fig06_stopping [6], fig07_zbar [7], fig08_vp_vs_n [8],
  fig09_vp_vs_A [9], fig10_vp_vs_Lstar [10], fig11_vp_vs_A_fixed_Lstar [11],
  fig12_Krot_Ktra [12], fig13_orientation_percolating [13], fig14_Z_vs_Lstar [14],
  fig15_contact_map [15], fig16_contact_angle_percolating [16], and
  figS1_trapped_Z (the Z = 5 claim: contacts and distinct bed spheres of trapped rods);
  figP1_throat_sizes and figP2_trapping_predicted (the pore network, analysis/pores_figures.py).

A rod's percolation ends at its arrest (docs/physics.md section 8): "trapped" in the captions
means arrested (trapped by the detector, or caged) at its arrest depth, as in the index
(docs/index.md); the regime (passing, trapping, undecided) is the index's `regime` column.
"""
import argparse
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LinearSegmentedColormap, LogNorm  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rodperc import h5 as rodperc_h5  # noqa: E402  (the package analysis/rodperc)

R_T = np.sqrt(3) / (2 - np.sqrt(3))  # 6.464: sphere trapping threshold (pore throat)
plt.rcParams.update({"font.size": 9, "axes.labelsize": 10, "legend.fontsize": 7, "figure.dpi": 100,
                     "savefig.dpi": 150, "mathtext.fontset": "cm"})

# Axis labels in the paper's notation.
L_Z = r"$z/d_\mathrm{L}$"
L_NTRAP = r"$N^\mathrm{trap}/N$"
L_LAMBDA = r"$\lambda/d_\mathrm{L}$"
L_LSTAR = r"$L_*$"
L_R = r"$R$"
L_A = r"$A$"
L_VP = r"$\tilde{v}_p$"
L_VPC = r"$\tilde{v}_p/\sqrt{R-R_p}$"
L_THETA = r"$\theta$ (deg)"
L_PR = r"$P_r(\theta)/\sin\theta$"
L_PC = r"$P_c(\theta)/\sin\theta$"
L_T = r"$t/\sqrt{d_\mathrm{L}/g}$"
L_DT = r"$\Delta t/\sqrt{d_\mathrm{L}/g}$"
L_DZ = r"$\Delta z/d_\mathrm{L}$"
L_ZBAR = r"$\bar{z}/d_\mathrm{L}$"
L_K = r"$K_\mathrm{rms}^\mathrm{rot}/K_\mathrm{rms}^\mathrm{tra}$"
L_Zm = r"$\langle Z \rangle$"
L_VZ = r"$\tilde{v}_z$"


class Unsupported(Exception):
    """The store cannot support this figure; the message says why."""


FIGURES = []


def figure(fid, what):
    def deco(fn):
        FIGURES.append((fid, what, fn))
        return fn
    return deco


def fmt(x, d=3):
    return ("%." + str(d) + "g") % x


def colours(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(0.05 + 0.85 * i / max(1, n - 1)) for i in range(n)]


class Ctx:
    def __init__(self, store, out, R=None, rodperc=None):
        self.s = store
        self.out = out
        self.rodperc = rodperc
        self.written, self.unsupported = [], []
        self.idx = store.index
        self.G = self.idx.table("groups") if self.idx else {}
        self.GN = self.idx.table("groups_n") if self.idx else {}
        self.TT = self.idx.table("tasks") if self.idx else {}
        self.CR = self.idx.table("critical") if self.idx else {}
        self.R_p = float(self.idx.attrs.get("R_p", 4.5)) if self.idx else 4.5
        self.R_choice = R

    def need_index(self):
        if self.idx is None:
            raise Unsupported("the store has no /index (run: rodperc index %s)" % self.s.path)
        if len(self.G.get("R", [])) == 0:
            raise Unsupported("the index has no (R, L*) group (no finished task)")
        if "arrested" not in self.G or "regime" not in self.G:
            raise Unsupported("the index was written by an older rodperc (index_version %s, before arrests): "
                              "run rodperc index %s again" % (self.idx.attrs.get("index_version", "?"), self.s.path))

    def series_R(self, want=None):
        """R of the single-R figures: --R, else 7 when present (the paper's), else the R with the
        most groups satisfying `want`."""
        self.need_index()
        R = self.G["R"]
        ok = np.ones(len(R), bool) if want is None else want
        cands = np.unique(R[ok])
        if len(cands) == 0:
            return None
        if self.R_choice is not None:
            m = np.isclose(cands, self.R_choice)
            return float(cands[m][0]) if m.any() else None
        if np.isclose(cands, 7).any():
            return 7.0
        counts = [np.sum(ok & np.isclose(R, r)) for r in cands]
        return float(cands[int(np.argmax(counts))])

    def rows_of(self, group_rows):
        """Task rows of groups (indices into the groups table)."""
        out = []
        for g in np.atleast_1d(group_rows):
            out += [int(x) for x in str(self.G["task_rows"][int(g)]).split(";") if x != ""]
        return sorted(set(out))

    def caption(self, rows, extra=""):
        t = self.s.tasks
        rows = sorted(set(int(r) for r in rows))
        if not rows:
            return "store %s%s" % (self.s.name, "; " + extra if extra else "")
        Rs = sorted(set(float(t["R"][r]) for r in rows))
        Ls = sorted(set(float(t["Lstar"][r]) for r in rows))
        seeds = sorted(set(int(t["seed"][r]) for r in rows))
        rods = int(sum(int(t["n_rods"][r]) for r in rows))
        rtxt = ", ".join(fmt(r) for r in Rs)
        ltxt = (fmt(Ls[0]) if len(Ls) == 1 else "%s to %s (%d values)" % (fmt(Ls[0]), fmt(Ls[-1]), len(Ls)))
        s = "store %s: %d task%s (R = %s; L* = %s; seeds %s), %d rods" % (
            self.s.name, len(rows), "" if len(rows) == 1 else "s", rtxt, ltxt,
            ",".join(str(x) for x in seeds), rods)
        return s + ("; " + extra if extra else "")

    def save(self, fig, fid, rows, extra=""):
        fig.text(0.5, 0.005, self.caption(rows, extra), ha="center", va="bottom", fontsize=5.5, wrap=True,
                 color="0.25")
        fig.tight_layout(rect=(0, 0.035, 1, 1))
        paths = []
        for ext in ("png", "pdf"):
            p = os.path.join(self.out, "%s.%s" % (fid, ext))
            fig.savefig(p)
            paths.append(p)
        plt.close(fig)
        self.written.append((fid, paths))


def group_mask(c, R=None, trapped=None, vp=False, rods_only=False):
    G = c.G
    m = np.ones(len(G["R"]), bool)
    if R is not None:
        m &= np.isclose(G["R"], R)
    if trapped is True:
        m &= G["arrested"] > 0
    if trapped is False:
        m &= G["arrested"] == 0
    if vp:
        m &= np.isfinite(G["vp_V"])
    if rods_only:
        m &= G["n"] != 1
    return m


def lstar_label(c, g):
    return r"$L_* = %s$, $A = %s$" % (fmt(c.G["Lstar"][g]), fmt(c.G["A"][g]))


def pick(idx, k):
    """At most k of the indices, evenly spread."""
    idx = list(idx)
    if len(idx) <= k:
        return idx
    sel = np.unique(np.round(np.linspace(0, len(idx) - 1, k)).astype(int))
    return [idx[i] for i in sel]


# ---------------------------------------------------------------------------------------------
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
    ax.set_xlabel(L_R)
    ax.set_ylabel(L_LSTAR)
    ax.set_ylim(0, max(1.05, G["Lstar"].max() * 1.05))
    ax.legend([h for h, _ in handles], [l for _, l in handles], loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2,
              fontsize=6.5)
    n_crit = int(np.sum(np.isfinite(c.CR.get("Lstar_c", np.array([])))))
    c.save(fig, "fig03_phase_diagram", c.rows_of(range(len(G["R"]))),
           "%d passing, %d trapping, %d undecided (R, L*): passing when the exact 95%% interval of lambda lies above "
           "%s x the depth percolated, trapping when below, else undecided (docs/index.md); L*_c fitted at %d R over "
           "the trapping points" % (passing.sum(), trapping.sum(), undecided.sum(), fmt(m), n_crit))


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
                           r"speed $< %s\,v_\mathrm{app}$: $s_d = %.2f \pm %.2f\,d_\mathrm{L}$" % (fmt(frac, 2), sdv, sde)))
        extra += ("; dotted: stopping distance s_d, where the aligned mean speed falls below %s of the approach speed "
                  "(v_app = %.3f)" % (fmt(frac, 2), G["s_d_v_approach_V"][g]))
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
    Rs = np.unique(G["R"][m])
    fig, ax = plt.subplots(figsize=(4.4, 3.4))
    for col, R in zip(colours(len(Rs)), Rs):
        gs = sorted(np.flatnonzero(m & np.isclose(G["R"], R)), key=lambda g: G["Lstar"][g])
        ax.errorbar(G["Lstar"][gs], G["Krot_over_Ktra"][gs], yerr=G["Krot_over_Ktra_err"][gs], fmt="o-", ms=4,
                    color=col, capsize=2, label=r"$R = %s$" % fmt(R))
    ax.axhline(0.5, color="red", lw=1)
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_K)
    ax.set_ylim(0, None)
    ax.legend()
    c.save(fig, "fig12_Krot_Ktra", c.rows_of(np.flatnonzero(m)),
           "rods only (a frictionless sphere never spins: K_rot = 0); error bars: jackknife over seeds")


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
    Rs = np.unique(G["R"][m])
    fig, ax = plt.subplots(figsize=(4.4, 3.4))
    for col, R in zip(colours(len(Rs)), Rs):
        gs = sorted(np.flatnonzero(m & np.isclose(G["R"], R)), key=lambda g: G["Lstar"][g])
        ax.errorbar(G["Lstar"][gs], G["Z_mean_in_contact"][gs], yerr=G["Z_mean_in_contact_err"][gs], fmt="o-", ms=4,
                    color=col, capsize=2, label=r"$R = %s$" % fmt(R))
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


# Pore-network figures (issue 13), kept in their own module: figP1_throat_sizes,
# figP2_trapping_predicted (they need `rodperc pores STORE --write`).
import pores_figures  # noqa: E402

pores_figures.register(figure, Unsupported)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store", help="rodperc store (HDF5), indexed with rodperc index")
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--R", type=float, help="size ratio of the single-R figures (default: 7 when present)")
    ap.add_argument("--rodperc", help="rodperc binary for fig01b (default: $RODPERC_BIN, build/rodperc, PATH)")
    ap.add_argument("--only", help="comma-separated figure ids to draw")
    ap.add_argument("--dpi", type=float, default=150, help="resolution of the PNG files [default: 150]")
    a = ap.parse_args(argv)
    plt.rcParams["savefig.dpi"] = a.dpi
    try:
        store = rodperc_h5.Store(a.store)
    except (OSError, ValueError) as e:
        print("figures: cannot read %s: %s" % (a.store, e), file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    c = Ctx(store, a.out, a.R, a.rodperc)
    only = set(a.only.split(",")) if a.only else None
    failed = []
    for fid, what, fn in FIGURES:
        if only and fid not in only:
            continue
        try:
            fn(c)
        except Unsupported as e:
            c.unsupported.append((fid, what, str(e)))
            plt.close("all")
        except Exception as e:  # a bug: report it, go on with the others, exit non-zero
            failed.append((fid, "%s: %s" % (type(e).__name__, e)))
            traceback.print_exc()
            plt.close("all")
    with open(os.path.join(a.out, "figures.txt"), "w") as fh:
        for fid, paths in c.written:
            what = next(w for f, w, _ in FIGURES if f == fid)
            fh.write("%s\t%s\t%s\n" % (fid, what, " ".join(os.path.basename(p) for p in paths)))
    with open(os.path.join(a.out, "unsupported.txt"), "w") as fh:
        for fid, what, why in c.unsupported:
            fh.write("%s\t%s\t%s\n" % (fid, what, why))
    print("figures: %s -> %s: %d written, %d unsupported%s" % (
        store.name, a.out, len(c.written), len(c.unsupported), ", %d FAILED" % len(failed) if failed else ""))
    for fid, paths in c.written:
        print("  wrote %s (%s)" % (fid, ", ".join(os.path.basename(p) for p in paths)))
    for fid, what, why in c.unsupported:
        print("  unsupported %s (%s): %s" % (fid, what, why))
    for fid, why in failed:
        print("  FAILED %s: %s" % (fid, why))
    store.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
