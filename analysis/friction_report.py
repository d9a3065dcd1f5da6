#!/usr/bin/python3
"""docs/FRICTION.md from the friction study (scripts/friction.sh, sweeps/friction.json).

    /usr/bin/python3 analysis/friction_report.py --study out/friction \
        --figures docs/figures/friction --notes analysis/friction_notes.md --out docs/FRICTION.md

Reads the index tables that `rodperc index --csv` wrote (DIR/index/*.csv) and the store (its
bed, its tasks' wall times) with h5py. Every number in the tables comes from those files; the
reading of them is the notes file, included as written.
"""
import argparse
import math
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from validation_report import bed_stats, find, git_head, num, pm, read_csv, same  # noqa: E402

THETA_BINS = 18  # theta_trap_hist: 5-degree bins over [0, 90] (docs/index.md)


def at_mu(rows, mu):
    return [r for r in rows if same(num(r, "mu"), mu)]


def mean_theta(r):
    """Mean polar angle [deg] of the arrested rods' axes, from the 5-degree histogram."""
    h = np.array([num(r, "theta_trap_hist_%d" % i) for i in range(THETA_BINS)])
    if not np.all(np.isfinite(h)) or h.sum() == 0:
        return math.nan
    mid = (np.arange(THETA_BINS) + 0.5) * 90.0 / THETA_BINS
    return float((h * mid).sum() / h.sum())


def fraction_z5(r):
    h = [num(r, "Z_trap_hist_%d" % i) for i in range(17)]
    tot = sum(x for x in h if math.isfinite(x))
    return h[5] / tot if tot else math.nan


def lam_text(r):
    lam = num(r, "lambda_d_L")
    if math.isfinite(lam):
        return pm(lam, num(r, "lambda_err_d_L"), 1)
    lo = num(r, "lambda_lo_d_L")
    return "> %.0f (95%%)" % lo if math.isfinite(lo) else "-"


def study_section(sdir, figdir_rel):
    ix = os.path.join(sdir, "index")
    G, C = read_csv(os.path.join(ix, "groups.csv")), read_csv(os.path.join(ix, "critical.csv"))
    store = os.path.join(sdir, "campaign.h5")
    bed = bed_stats(store)
    with h5py.File(store, "r") as f:
        wall = f["tasks/wall_s"][()]
        rod_steps = f["tasks/rod_steps"][()]
        n_rods = f["tasks/n_rods"][()]
    mus = sorted(set(num(r, "mu") for r in G))
    out = []
    out.append("Store: `%s` (%d tasks, %d rods each; bed of %d spheres, box %.2f x %.2f x %.2f d_L, phi = %.4f; "
               "rodperc %s). Compute: %.2f core-hours of DEM (sum of the tasks' wall times; this run shared 2 cores with other work at a load of 4 to 6), %.2e rod-steps." % (
                   store, len(wall), int(n_rods[0]) if len(n_rods) else 0, 3000, *bed["box"], bed["phi"],
                   bed["code_version"], float(np.sum(wall)) / 3600, float(np.sum(rod_steps))))
    out.append("")
    out.append("### Critical length per mu (R = 7)")
    out.append("")
    out.append("| mu | L*_c | c | chi2/dof | trapping L* fitted | longest passing L* | shortest trapping L* |")
    out.append("|---|---|---|---|---|---|---|")
    for mu in mus:
        k = next((r for r in at_mu(C, mu) if same(num(r, "R"), 7)), None)
        if k is None:
            continue
        lc = pm(num(k, "Lstar_c"), num(k, "Lstar_c_err"))
        if not math.isfinite(num(k, "Lstar_c")):
            lc = "- (%s)" % k.get("reason", "")
        out.append("| %g | %s | %s | %s | %d | %s | %s |" % (
            mu, lc, pm(num(k, "c"), num(k, "c_err"), 2),
            "%.1f" % num(k, "chi2_dof") if math.isfinite(num(k, "chi2_dof")) else "-", int(num(k, "points")),
            k["Lstar_pass_max"] or "-", k["Lstar_trap_min"] or "-"))
    out.append("")
    out.append("### Per (L*, mu)")
    out.append("")
    out.append("Regime by the index's rule (the 95% Poisson interval of lambda against 10 x the depth explored); "
               "arrested = trapped by the detector or caged, at the end of the 100 T; lambda from the arrest depths "
               "with rods still free censored (no fit: the 95% lower bound); v_p from z_bar(tau), each rod until "
               "its arrest; theta and Z of the arrested rods (theta from vertical: an isotropic axis has a mean of 57.3 deg, a horizontal one 90).")
    out.append("")
    out.append("| L* | mu | regime | arrested / rods | lambda [d_L] | v_p~ [V] | mean theta at arrest [deg] | "
               "<Z> at arrest | Z = 5 share | <Z> percolating | K_rot/K_tra |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|")
    Ls = sorted(set(num(r, "Lstar") for r in G if same(num(r, "R"), 7)))
    for L in Ls:
        for mu in mus:
            r = find(at_mu(G, mu), 7, Lstar=L)
            if r is None:
                continue
            arr = int(num(r, "arrested"))
            out.append("| %s | %g | %s | %d / %d | %s | %s | %s | %s | %s | %s | %s |" % (
                "%.3g" % L + (" (sphere)" if int(num(r, "n")) == 1 else ""), mu, r["regime"], arr,
                int(num(r, "rods")), lam_text(r), pm(num(r, "vp_V"), num(r, "vp_err_V")),
                "%.1f" % mean_theta(r) if arr >= 10 else "-",
                "%.2f" % num(r, "Z_trap_mean") if arr >= 10 else "-",
                "%.2f" % fraction_z5(r) if arr >= 10 else "-",
                "%.2f" % num(r, "Z_mean_in_contact") if math.isfinite(num(r, "Z_mean_in_contact")) else "-",
                "%.2f" % num(r, "Krot_over_Ktra") if math.isfinite(num(r, "Krot_over_Ktra")) else "-"))
    out.append("")
    out.append("### Figures")
    out.append("")
    for fid, what in (("figF1_friction_regime", "the regime in the (L*, mu) plane and the arrested fraction"),
                      ("figF2_friction_lambda", "lambda(L*) per mu with c/(L* - L*_c); L*_c and c against mu"),
                      ("figF3_friction_vp", "v_p against L* per mu"),
                      ("figF4_friction_orientation", "axis orientation and contacts of the arrested rods per mu")):
        out.append("**%s**: %s.\n\n![%s](%s/%s.png)\n" % (fid, what, fid, figdir_rel, fid))
    out.append("The paper's Fig. 2 at each mu (trapped fraction against depth with its exponential fits; "
               "lambda(L*) with the divergence fit):\n")
    for mu in mus:
        out.append("![fig02 at mu = %g](%s/fig02_trapped_fraction_mu%g.png)\n" % (mu, figdir_rel, mu))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description="docs/FRICTION.md from the friction study")
    ap.add_argument("--study", default="out/friction")
    ap.add_argument("--figures", default="docs/figures/friction")
    ap.add_argument("--notes", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "friction_notes.md"))
    ap.add_argument("--out", default="docs/FRICTION.md")
    a = ap.parse_args()
    rel = os.path.relpath(a.figures, os.path.dirname(os.path.abspath(a.out)))
    notes = open(a.notes).read() if os.path.exists(a.notes) else ""
    text = [
        "# Friction: a first study",
        "",
        "Written by `scripts/friction.sh` (`analysis/friction_report.py`, commit %s) from "
        "`sweeps/friction.json`: R = 7, the sphere and rods of L* = 0.21 to 1 at the paper's n, sliding "
        "friction mu = 0, 0.1, 0.3, 0.5, 1000 rods per task, 100 T, one bed of the paper's protocol. The "
        "contact law is the Cundall-Strack tangential spring-dashpot with a Coulomb limit "
        "(k_t = 2/7 k_n, gamma_t = gamma_n / 2) and the rod turns as a full rigid body with its axial "
        "inertia (docs/physics.md sections 3.1 and 4.1); mu = 0 is the frictionless model of the paper, "
        "bit for bit. The paper's conclusion names friction as the first extension, \"which introduces "
        "tangential resistance and will modify both trapping and orientation dynamics\": the tables below "
        "say how much." % git_head(),
        "",
        notes.strip(),
        "",
        "## The numbers",
        "",
        study_section(a.study, rel),
        "",
        "## Reproducing",
        "",
        "```sh",
        "bash scripts/friction.sh     # the sweep (resumes a finished store), the index, the figures, this page",
        "build/rodperc index out/friction/campaign.h5                         # the tables, one row per mu",
        "/usr/bin/python3 analysis/figures.py out/friction/campaign.h5 --out DIR --mu 0.3   # the paper's figures at mu = 0.3",
        "```",
        "",
    ]
    with open(a.out, "w") as fh:
        fh.write("\n".join(text))
    print("friction_report: wrote %s" % a.out)


if __name__ == "__main__":
    main()
