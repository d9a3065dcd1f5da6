"""Friction (figF1-figF4, not in the paper: its future work, docs/FRICTION.md): the regime in the
(L*, mu) plane, the arrested fraction, lambda and v_p against L* at each mu, L*_c(mu), and the
orientation and contacts of arrested rods. They read every mu of the index (c.ALL_G, c.ALL_CR);
the paper's figures are drawn at one mu (figures.py --mu)."""

import matplotlib.pyplot as plt
import numpy as np

from .context import Unsupported, figure
from .style import L_LAMBDA, L_LSTAR, L_PR, L_THETA, L_VP, colours, fmt

L_MU = r"$\mu$"


def _series(c):
    """(R, mus, groups per mu sorted by L*) of the friction figures: the R with the most mu
    values (7 or --R first), needing at least two mu."""
    c.need_index()
    G = c.ALL_G
    if "mu" not in G:
        raise Unsupported("the index has no mu column (index_version < 3): run rodperc index again")
    Rs = np.unique(G["R"])
    if c.R_choice is not None:
        Rs = Rs[np.isclose(Rs, c.R_choice)]
    best = None
    for R in Rs:
        mus = sorted(set(float(m) for m in G["mu"][np.isclose(G["R"], R)]))
        key = (len(mus), np.isclose(R, 7))
        if best is None or key > best[0]:
            best = (key, float(R), mus)
    if best is None or len(best[2]) < 2:
        raise Unsupported("needs groups at two or more friction coefficients mu at one R (a sweep grid with "
                          "\"mu\": [...])")
    R, mus = best[1], best[2]
    per_mu = [sorted(np.flatnonzero(np.isclose(G["R"], R) & (G["mu"] == m)), key=lambda g: G["Lstar"][g])
              for m in mus]
    return R, mus, per_mu


def _rows(c, groups):
    return c.rows_of(groups, c.ALL_G)


def _critical(c, R, mu):
    CR = c.ALL_CR
    if "mu" not in CR:
        return None
    k = np.flatnonzero(np.isclose(CR["R"], R) & (CR["mu"] == mu))
    return int(k[0]) if len(k) else None


@figure("figF1_friction_regime", "regime in the (L*, mu) plane at one R, lambda shaded, L*_c(mu)")
def fig_friction_regime(c):
    R, mus, per_mu = _series(c)
    G = c.ALL_G
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(8.4, 3.6), gridspec_kw={"width_ratios": [1.5, 1]})
    marks = {1: ("v", "passing"), 0: ("s", "trapping"), -1: ("x", "undecided")}
    lam_all = np.concatenate([G["lambda_d_L"][gs] for gs in per_mu])
    lam_ok = lam_all[np.isfinite(lam_all)]
    norm = plt.Normalize(0, np.log10(lam_ok.max()) if len(lam_ok) else 1)
    cmap = plt.get_cmap("magma_r")
    seen = set()
    for m, gs in zip(mus, per_mu):
        for g in gs:
            reg = int(G["passing"][g])
            mk, lab = marks[reg]
            lam = G["lambda_d_L"][g]
            col = cmap(norm(np.log10(lam))) if reg == 0 and np.isfinite(lam) else "k"
            ax.plot(G["Lstar"][g], m, mk, ms=7, mfc=col if reg == 0 else "none", mec="k" if reg != -1 else "0.4",
                    label=lab if lab not in seen else None)
            seen.add(lab)
    Lc, Lce, mc = [], [], []
    for m in mus:
        k = _critical(c, R, m)
        if k is not None and np.isfinite(c.ALL_CR["Lstar_c"][k]):
            Lc.append(c.ALL_CR["Lstar_c"][k])
            Lce.append(c.ALL_CR["Lstar_c_err"][k])
            mc.append(m)
    if Lc:
        ax.errorbar(Lc, mc, xerr=Lce, fmt="r|-", ms=12, lw=1, capsize=3, label=r"$L_*^c(\mu)$")
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_MU)
    ax.set_title("(a) regime at R = %s; filled: trapping, colour log10 lambda" % fmt(R), fontsize=8)
    ax.legend(loc="upper right", fontsize=6)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, label=r"$\log_{10}\lambda/d_\mathrm{L}$")
    for col, m, gs in zip(colours(len(mus)), mus, per_mu):
        bx.errorbar(G["Lstar"][gs], G["arrested_fraction"][gs], yerr=G["arrested_fraction_err"][gs], fmt="o-",
                    ms=3.5, color=col, capsize=2, label=r"$\mu = %s$" % fmt(m))
    bx.set_xlabel(L_LSTAR)
    bx.set_ylabel("arrested fraction at the end of the run")
    bx.set_ylim(-0.02, 1.02)
    bx.legend(fontsize=6)
    bx.set_title("(b) arrested (trapped or caged) rods", fontsize=8)
    extra = "regime by the index's rule (docs/index.md); L*_c(mu) from lambda = c/(L* - L*_c) over trapping points"
    c.save(fig, "figF1_friction_regime", _rows(c, np.concatenate(per_mu)), extra)


@figure("figF2_friction_lambda", "lambda vs L* at each mu with the divergence fits; L*_c and c vs mu")
def fig_friction_lambda(c):
    R, mus, per_mu = _series(c)
    G = c.ALL_G
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(8.4, 3.6), gridspec_kw={"width_ratios": [1.5, 1]})
    any_lam = False
    for col, m, gs in zip(colours(len(mus)), mus, per_mu):
        ok = [g for g in gs if np.isfinite(G["lambda_d_L"][g])]
        if not ok:
            continue
        any_lam = True
        ax.errorbar(G["Lstar"][ok], G["lambda_d_L"][ok], yerr=G["lambda_err_d_L"][ok], fmt="o", ms=4, color=col,
                    capsize=2, label=r"$\mu = %s$" % fmt(m))
        k = _critical(c, R, m)
        if k is not None and np.isfinite(c.ALL_CR["Lstar_c"][k]):
            Lc, cc = c.ALL_CR["Lstar_c"][k], c.ALL_CR["c"][k]
            L = G["Lstar"][ok]
            xx = np.linspace(Lc + 0.3 * (L.min() - Lc), L.max() * 1.03, 200)
            ax.plot(xx, cc / (xx - Lc), "-", lw=1, color=col)
    if not any_lam:
        raise Unsupported("no lambda fit at any mu")
    ax.set_yscale("log")
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_LAMBDA)
    ax.legend(fontsize=6)
    ax.set_title("(a) penetration length; lines: c/(L* - L*_c) per mu", fontsize=8)
    rows = [(m, _critical(c, R, m)) for m in mus]
    rows = [(m, k) for m, k in rows if k is not None and np.isfinite(c.ALL_CR["Lstar_c"][k])]
    if rows:
        mm = [m for m, _ in rows]
        bx.errorbar(mm, [c.ALL_CR["Lstar_c"][k] for _, k in rows], yerr=[c.ALL_CR["Lstar_c_err"][k] for _, k in rows],
                    fmt="ko-", ms=4, capsize=2, label=r"$L_*^c$")
        b2 = bx.twinx()
        b2.errorbar(mm, [c.ALL_CR["c"][k] for _, k in rows], yerr=[c.ALL_CR["c_err"][k] for _, k in rows], fmt="s--",
                    color="tab:blue", ms=3.5, capsize=2)
        b2.set_ylabel("c (squares)", color="tab:blue")
    else:
        bx.text(0.5, 0.5, "no L*_c fit", transform=bx.transAxes, ha="center")
    bx.set_xlabel(L_MU)
    bx.set_ylabel(r"$L_*^c$ (circles)")
    bx.set_title("(b) critical length and prefactor vs mu", fontsize=8)
    c.save(fig, "figF2_friction_lambda", _rows(c, np.concatenate(per_mu)),
           "arrested rods at their arrest depth, rods still free censored (docs/index.md)")


@figure("figF3_friction_vp", "v_p vs L* at each mu (rods until their arrest)")
def fig_friction_vp(c):
    R, mus, per_mu = _series(c)
    G = c.ALL_G
    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    drawn = []
    for col, m, gs in zip(colours(len(mus)), mus, per_mu):
        ok = [g for g in gs if np.isfinite(G["vp_V"][g])]
        if not ok:
            continue
        drawn += ok
        ax.errorbar(G["Lstar"][ok], G["vp_V"][ok], yerr=G["vp_err_V"][ok], fmt="o-", ms=4, color=col, capsize=2,
                    label=r"$\mu = %s$" % fmt(m))
    if not drawn:
        raise Unsupported("no v_p at any mu")
    ax.set_xlabel(L_LSTAR)
    ax.set_ylabel(L_VP)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=6)
    ax.set_title("percolation velocity at R = %s" % fmt(R), fontsize=8)
    c.save(fig, "figF3_friction_vp", _rows(c, drawn), "v_p: slope of z_bar(tau), each rod until its arrest")


@figure("figF4_friction_orientation", "orientation and contacts of arrested rods at each mu")
def fig_friction_orientation(c):
    R, mus, per_mu = _series(c)
    G = c.ALL_G
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(8.4, 3.4))
    hist = np.asarray(G["theta_trap_hist"])
    nb = hist.shape[1]
    mid = (np.arange(nb) + 0.5) * 90.0 / nb
    used = []
    for col, m, gs in zip(colours(len(mus)), mus, per_mu):
        rods = [g for g in gs if G["n"][g] != 1 and G["arrested"][g] >= 20]
        if not rods:
            continue
        used += rods
        # Pooled over the rod lengths at this mu: the arrested rods' P_r(theta)/sin(theta).
        h = hist[rods].sum(axis=0).astype(float)
        edges = np.linspace(0, 90, nb + 1) * np.pi / 180
        solid = np.cos(edges[:-1]) - np.cos(edges[1:])
        ax.plot(mid, h / h.sum() / solid, "o-", ms=3, color=col, label=r"$\mu = %s$ (%d rods)" % (fmt(m), h.sum()))
        zm = [g for g in gs if np.isfinite(G["Z_trap_mean"][g]) and G["arrested"][g] >= 20]
        bx.plot(G["Lstar"][zm], G["Z_trap_mean"][zm], "o-", ms=4, color=col, label=r"$\mu = %s$" % fmt(m))
    if not used:
        raise Unsupported("no rod length with 20 arrested rods at any mu")
    ax.axhline(1, color="0.5", ls=":", lw=0.8)
    ax.set_xlabel(L_THETA)
    ax.set_ylabel(L_PR)
    ax.legend(fontsize=6)
    ax.set_title(r"(a) axis of arrested rods, pooled over $L_*$ (1: isotropic)", fontsize=8)
    bx.set_xlabel(L_LSTAR)
    bx.set_ylabel(r"$\langle Z \rangle$ at arrest")
    bx.legend(fontsize=6)
    bx.set_title("(b) contacts of arrested rods", fontsize=8)
    c.save(fig, "figF4_friction_orientation", _rows(c, used),
           "theta: polar angle of the axis from vertical of arrested rods (at the trap, or at the end of the run if caged)")

