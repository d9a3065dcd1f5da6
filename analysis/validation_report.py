#!/usr/bin/python3
"""docs/VALIDATION.md from the validation and sensitivity stores (scripts/validation.sh).

    /usr/bin/python3 analysis/validation_report.py --validation out/validation \
        [--sensitivity out/sensitivity] --figures docs/figures/validation --out docs/VALIDATION.md

Reads the index tables that `rodperc index --csv` wrote (DIR/index/*.csv for the validation
store, DIR/<name>/tasks.csv per sensitivity store) and the stores themselves (task inputs, beds)
with h5py. Every number printed comes from those files; the paper's values are the targets of
docs/physics.md section 11.
"""
import argparse
import csv
import math
import os
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rodperc_h5  # noqa: E402


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def num(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError, TypeError):
        return math.nan


def pm(x, e, d=3):
    if not math.isfinite(x):
        return "-"
    if not math.isfinite(e):
        return ("%." + str(d) + "f") % x
    return ("%." + str(d) + "f +- %." + str(d) + "f") % (x, e)


def same(a, b, tol=1e-6):
    return abs(a - b) < tol * max(1.0, abs(a))


def find(rows, R, Lstar=None, n=None, A=None):
    for r in rows:
        if not same(num(r, "R"), R):
            continue
        if Lstar is not None and not same(num(r, "Lstar"), Lstar, 1e-3):
            continue
        if A is not None and not same(num(r, "A"), A, 1e-3):
            continue
        if n is not None and int(num(r, "n")) != n:
            continue
        return r
    return None


def bed_stats(store_path):
    with h5py.File(store_path, "r") as f:
        ids = [rodperc_h5._text(x) for x in f["beds/ids"][()].tolist()]
        b = f["beds"][ids[0]]
        return {"box": b["box_d_L"][()], "phi": float(b["phi"][()]), "g_peak_r": float(b["g_peak_r_d_L"][()]),
                "median_nn": float(b["median_nn_distance_d_L"][()]), "max_overlap": float(b["max_overlap_d_L"][()]),
                "code_version": rodperc_h5._text(f.attrs.get("code_version", b""))}


def mean_vz(f):
    """-<v_z> over each task's percolating samples (/perc): the paper's other route to v_p,
    v_z(theta) integrated over P_r(theta)."""
    vs, ns = f["perc/v_sum_V"][()], f["perc/samples"][()]
    with np.errstate(invalid="ignore", divide="ignore"):
        return -vs[:, 2] / ns


def git_head():
    try:
        return subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True,
                              cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def validation_section(vdir, figdir_rel):
    ix = os.path.join(vdir, "index")
    G, Gn, C = (read_csv(os.path.join(ix, n + ".csv")) for n in ("groups", "groups_n", "critical"))
    store = os.path.join(vdir, "campaign.h5")
    bed = bed_stats(store)
    with h5py.File(store, "r") as f:
        vsum, nsamp = f["perc/v_sum_V"][()][:, 2], f["perc/samples"][()]

    def vz_perc(r):
        rows = [int(x) for x in str(r.get("task_rows", "")).split(";") if x.strip()]
        n = sum(nsamp[i] for i in rows)
        return -sum(vsum[i] for i in rows) / n if n else math.nan
    out = []
    rows = []  # (quantity, rodperc, paper, verdict)

    def row(q, v, paper, ok=None):
        rows.append((q, v, paper, "" if ok is None else ("yes" if ok else "**no**")))

    box = bed["box"]
    row("bed box (N_bed = 3000, phi = 0.60) [d_L]", "%.2f x %.2f x %.2f" % tuple(box), "11.33 x 11.33 x 20.39",
        abs(box[0] - 11.33) < 0.01 and abs(box[2] - 20.39) < 0.01)
    row("bed phi, g(r) peak [d_L], median nearest-neighbour distance [d_L]",
        "%.4f, %.3f, %.4f" % (bed["phi"], bed["g_peak_r"], bed["median_nn"]), "0.6001, 1, about 1.003",
        abs(bed["phi"] - 0.6) < 0.001 and abs(bed["g_peak_r"] - 1) < 0.03)
    # Spheres: trap below R_t = 6.464, pass above.
    for R in (5, 6, 6.46, 7):
        g = find(G, R, A=1)
        if g is None:
            continue
        want = "trapping" if R < 6.4641 else "passing"
        # R = 6.46 is 0.06% below R_t: it traps only in throats of exactly touching spheres.
        row("sphere R = %g: regime (arrested fraction)" % R, "%s (%.3f)" % (g["regime"], num(g, "arrested_fraction")),
            want + " (R_t = 6.464)", None if abs(R - 6.46) < 1e-6 else g["regime"] == want)
    for R in (5, 6, 6.46, 7):
        g = find(G, R, A=1)
        if g is None:
            continue
        v = num(g, "vp_V")
        e = num(g, "vp_err_V")
        row("sphere R = %g: v_p~" % R, pm(v, e), "0.25 to 0.36",
            0.25 - 2 * e <= v <= 0.36 + 2 * e if math.isfinite(v) else None)
    for L in (0.21, 0.3, 0.43):
        g = find(G, 7, Lstar=L)
        if g is None:
            continue
        row("R = 7, L* = %g: regime (arrested / rods)" % L, "%s (%d / %d)" % (g["regime"], num(g, "arrested"), num(g, "rods")),
            "passing (never trapped for L* <= 0.43)", g["regime"] == "passing")
    for R, Lc, c in ((7, 0.52, 1.1), (8, None, None)):
        k = next((r for r in C if same(num(r, "R"), R)), None)
        if k is None:
            continue
        paper_lc = "~%.2f" % Lc if Lc else "not stated (L*_c grows with R, Fig. 3)"
        paper_c = "~%.1f" % c if c else "not stated"
        row("R = %g: L*_c (fit chi2/dof %.1f over %d trapping L*)" % (R, num(k, "chi2_dof"), num(k, "points")),
            pm(num(k, "Lstar_c"), num(k, "Lstar_c_err")), paper_lc, None)
        row("R = %g: c" % R, pm(num(k, "c"), num(k, "c_err"), 2), paper_c, None)
        row("R = %g: longest passing L*, shortest trapping L*" % R, "%s, %s" % (k["Lstar_pass_max"], k["Lstar_trap_min"]),
            "passing up to 0.43 at R = 7" if R == 7 else "-", None)
    g = find(G, 7, Lstar=1.0)
    if g is not None:
        tf = read_csv(os.path.join(ix, "groups_trapfrac.csv"))
        km15 = math.nan
        for r in tf:
            if same(num(r, "R"), 7) and same(num(r, "Lstar"), 1.0, 1e-3):
                d = [num(r, "trapfrac_depth_d_L_%d" % i) for i in range(101)]
                f = [num(r, "trapfrac_km_%d" % i) for i in range(101)]
                dd = [(abs(x - 15), y) for x, y in zip(d, f) if math.isfinite(x) and math.isfinite(y)]
                if dd and min(dd)[0] < 1.0:
                    km15 = min(dd)[1]
        row("R = 7, L* = 1: arrested fraction (at the end; Kaplan-Meier above 15 d_L)",
            "%.3f; %s" % (num(g, "arrested_fraction"), "%.3f" % km15 if math.isfinite(km15) else "no rod at risk at 15 d_L"),
            "~1 above depth ~15 d_L", num(g, "arrested_fraction") > 0.95)
        zh = [num(g, "Z_trap_hist_%d" % i) for i in range(17)]
        dh = [num(g, "distinct_trap_hist_%d" % i) for i in range(17)]
        tot = sum(zh)
        row("R = 7, L* = 1: arrested rods with Z = 5; with 4 / 3 distinct spheres",
            "%.3f; %.3f / %.3f" % (zh[5] / tot, dh[4] / tot, dh[3] / tot) if tot else "-",
            "Z = 5 for every trapped rod, mostly 4 distinct, sometimes 3", tot and zh[5] / tot > 0.9)
    # v_p and its n-independence.
    for L, ns, paper in ((0.43, (5, 7, 9), 0.28), (1.0, (8, 11, 15), 0.20)):
        vals = []
        for n in ns:
            g = find(Gn, 7, Lstar=L, n=n)
            if g is not None:
                vals.append((n, num(g, "vp_V"), num(g, "vp_err_V")))
        if not vals:
            continue
        v = np.array([x[1] for x in vals])
        e = np.array([x[2] for x in vals])
        mean = float(np.sum(v / e**2) / np.sum(1 / e**2))
        chi2 = float(np.sum((v - mean) ** 2 / e**2))
        spread = (v.max() - v.min()) / mean
        row("R = 7, L* = %g: v_p~ at n = %s" % (L, ", ".join(str(x[0]) for x in vals)),
            "; ".join(pm(x[1], x[2]) for x in vals), "%.2f, independent of n" % paper)
        row("R = 7, L* = %g: mean -v_z~ of percolating samples at the same n" % L,
            "; ".join("%.3f" % vz_perc(find(Gn, 7, Lstar=L, n=x[0])) for x in vals), "%.2f" % paper)
        row("R = 7, L* = %g: n-independence (chi2/dof of a constant; spread)" % L,
            "%.2f (dof %d); %.1f%%" % (chi2 / max(1, len(vals) - 1), len(vals) - 1, 100 * spread), "n-independent",
            spread < 0.10 and chi2 / max(1, len(vals) - 1) < 4)
    g = find(G, 7, Lstar=0.71)
    if g is not None:
        row("R = 7, L* = 0.71: s_d [d_L] (speed falls below 0.85 of the approach)",
            pm(num(g, "s_d_d_L"), num(g, "s_d_err_d_L"), 2), "~0.5")
        row("R = 7, L* = 0.71: s_d [d_L] (second estimate: model fit)",
            pm(num(g, "s_d_model_d_L"), num(g, "s_d_model_err_d_L"), 2), "~0.5")
    # <Z>, K_rot/K_tra and the collapse over the R = 7 length series.
    series = sorted([r for r in G if same(num(r, "R"), 7)], key=lambda r: num(r, "Lstar"))
    row("R = 7: <Z> of percolating rods over L* = %s" % ", ".join("%.3g" % num(r, "Lstar") for r in series),
        ", ".join("%.2f" % num(r, "Z_mean_in_contact") for r in series), "1 to 2, broad minimum near 1 for 0.2 <= L* <= 0.4")
    row("R = 7: K_rot/K_tra over the same L*", ", ".join("%.2f" % num(r, "Krot_over_Ktra") for r in series),
        "< 1, near equipartition for 0.15 <= L* < 0.3, falling with L*")
    coll = []
    for L in (0.43, 0.6, 0.71, 0.86, 1.0):
        a, b = find(G, 7, Lstar=L), find(G, 8, Lstar=L)
        if a is not None and b is not None:
            coll.append("%.2f: %.3f / %.3f" % (L, num(a, "vp_collapsed"), num(b, "vp_collapsed")))
    row("collapse v_p~/sqrt(R - 4.5) at L*: R = 7 / R = 8", "; ".join(coll), "one curve, roughly linear decrease with L*")

    out.append("| quantity | rodperc | paper | agrees |")
    out.append("|---|---|---|---|")
    out.extend("| %s | %s | %s | %s |" % r for r in rows)
    # The whole groups table, for reference.
    out.append("")
    out.append("Every (R, L*) of the validation campaign (pooled; lengths d_L, speeds V; s_d from the aligned speed):")
    out.append("")
    out.append("| R | L* | n | rods | arrested | caged | unpaused | regime | lambda | lambda 95% | v_p~ | -v_z~ perc | v_p~/sqrt(R-4.5) | s_d | <Z> | K_rot/K_tra |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(Gn, key=lambda r: (num(r, "R"), num(r, "Lstar"), num(r, "n"))):
        lo, hi = num(r, "lambda_lo_d_L"), num(r, "lambda_hi_d_L")
        out.append("| %g | %.3g | %d | %d | %d | %d | %d | %s | %s | %.3g-%s | %s | %.3f | %s | %s | %.2f | %.3f |" % (
            num(r, "R"), num(r, "Lstar"), num(r, "n"), num(r, "rods"), num(r, "arrested"), num(r, "caged"), num(r, "unpaused"),
            r["regime"], pm(num(r, "lambda_d_L"), num(r, "lambda_err_d_L"), 2), lo, "inf" if math.isinf(hi) else "%.3g" % hi,
            pm(num(r, "vp_V"), num(r, "vp_err_V")), vz_perc(r), pm(num(r, "vp_collapsed"), num(r, "vp_collapsed_err")),
            pm(num(r, "s_d_d_L"), num(r, "s_d_err_d_L"), 2), num(r, "Z_mean_in_contact"), num(r, "Krot_over_Ktra")))
    figs = sorted(f for f in os.listdir(figdir_rel) if f.endswith(".png")) if os.path.isdir(figdir_rel) else []
    return out, bed, figs


def pores_of(store, rodperc):
    """{bed_id: narrowest throat [d_L]} from `rodperc pores STORE --json` (nothing without a binary)."""
    if not rodperc:
        return {}
    r = subprocess.run([rodperc, "pores", store, "--json", "--walkers", "10"], capture_output=True, text=True)
    if r.returncode != 0:
        return {}
    import json
    return {b["bed_id"]: float(b["narrowest_throat_d_L"]) for b in json.loads(r.stdout)}


def five_beds_section(vdir, rodperc):
    """Per bed: its sphere threshold against its narrowest throat; at R = 7 and 8 the estimators of lambda side by
    side, L*_c and c three ways, and s_d at every trapping length, every error including the beds' variance."""
    ix = os.path.join(vdir, "index")
    G, T, C = (read_csv(os.path.join(ix, n + ".csv")) for n in ("groups", "tasks", "critical"))
    store = os.path.join(vdir, "campaign.h5")
    with h5py.File(store, "r") as f:
        t = f["tasks"]
        seed_bed = {int(s): rodperc_h5._text(b) for s, b in zip(t["seed"][()], t["bed_id"][()])}
        phis = {rodperc_h5._text(b): float(f["beds"][rodperc_h5._text(b)]["phi"][()]) for b in f["beds/ids"][()]}
    throats = pores_of(store, rodperc)
    out = ["Beds (the paper's protocol, 3000 spheres): each bed's sphere threshold, where trapping stops on the "
           "campaign's R grid (the largest R at which a sphere arrested, and the next R of the grid, at which none "
           "did), against the size ratio d_L / d_throat of its narrowest throat (`rodperc pores`): a sphere of "
           "larger R fits through every throat of the bed.", "",
           "| bed seed | bed | phi | spheres arrest up to R | none arrest from R | d_L / narrowest throat |",
           "|---|---|---|---|---|---|"]
    for seed in sorted(seed_bed):
        sph = sorted((num(r, "R"), int(num(r, "arrested"))) for r in T
                     if int(num(r, "seed")) == seed and int(num(r, "n")) == 1 and same(num(r, "A"), 1))
        last_trap = max([R for R, a in sph if a > 0], default=math.nan)
        first_free = min([R for R, a in sph if a == 0 and (not math.isfinite(last_trap) or R > last_trap)],
                         default=math.nan)
        b = seed_bed[seed]
        thr = throats.get(b, math.nan)
        out.append("| %d | %s | %.4f | %s | %s | %s |" % (seed, b, phis.get(b, math.nan), pm(last_trap, math.nan, 2),
                                                          pm(first_free, math.nan, 2), pm(1 / thr, math.nan, 3)))
    out += ["", "Penetration length at R = 7 and 8, three estimators: the index's (censored least squares), the "
            "maximum-likelihood check, and the paper's own (N_trap/N over all rods, unweighted; docs/index.md); the "
            "paper's law lambda = 1.1/(L* - 0.52) at R = 7 beside them. Errors include the bed-to-bed variance "
            "(`errors` column: the larger of within-bed and the delete-one-bed jackknife).", "",
            "| R | L* | rods | arrested | regime (ours / paper's rule) | lambda | lambda_ml | lambda_paper | "
            "lambda_inst (its criterion) | paper's law (R = 7) | s_d (last crossing) | s_d first crossing | s_d model |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted((r for r in G if int(num(r, "n")) != 1 and (same(num(r, "R"), 7) or same(num(r, "R"), 8))),
                    key=lambda r: (num(r, "R"), num(r, "Lstar"))):
        L = num(r, "Lstar")
        law = 1.1 / (L - 0.52) if same(num(r, "R"), 7) and L > 0.52 else math.nan
        out.append("| %g | %.3g | %d | %d | %s / %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            num(r, "R"), L, num(r, "rods"), num(r, "arrested"), r["regime"],
            "passing" if int(num(r, "passing_paper")) == 1 else "trapping",
            pm(num(r, "lambda_d_L"), num(r, "lambda_err_d_L"), 2),
            pm(num(r, "lambda_ml_d_L"), num(r, "lambda_ml_err_d_L"), 2),
            pm(num(r, "lambda_paper_d_L"), num(r, "lambda_paper_err_d_L"), 2),
            pm(num(r, "lambda_inst_d_L"), num(r, "lambda_inst_err_d_L"), 2), pm(law, math.nan, 2),
            pm(num(r, "s_d_d_L"), num(r, "s_d_err_d_L"), 2), pm(num(r, "s_d_first_d_L"), num(r, "s_d_first_err_d_L"), 2),
            pm(num(r, "s_d_model_d_L"), num(r, "s_d_model_err_d_L"), 2)))
    out += ["", "L*_c and c three ways (paper at R = 7: L*_c ~ 0.52, c ~ 1.1): the index's fit over every trapping and "
            "undecided length, the paper's way (its estimator on its grid 0.54-1, unweighted), and with a free "
            "exponent nu (the paper's law: nu = 1).", "",
            "| R | points | L*_c | c | chi2/dof | L*_c (paper's way) | c (paper's way) | L*_c, c (instantaneous "
            "criterion) | nu | L*_c (free nu) | chi2/dof (free nu) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in C:
        if num(c, "R") < 6.5:
            continue
        out.append("| %g | %d | %s | %s | %s | %s | %s | %s, %s | %s | %s | %s |" % (
            num(c, "R"), num(c, "points"), pm(num(c, "Lstar_c"), num(c, "Lstar_c_err")), pm(num(c, "c"), num(c, "c_err"), 2),
            pm(num(c, "chi2_dof"), math.nan, 1), pm(num(c, "Lstar_c_paper"), num(c, "Lstar_c_paper_err")),
            pm(num(c, "c_paper"), num(c, "c_paper_err"), 2), pm(num(c, "Lstar_c_inst"), num(c, "Lstar_c_inst_err")),
            pm(num(c, "c_inst"), num(c, "c_inst_err"), 2), pm(num(c, "nu"), num(c, "nu_err"), 2),
            pm(num(c, "Lstar_c_nu"), num(c, "Lstar_c_nu_err")), pm(num(c, "nu_chi2_dof"), math.nan, 1)))
    return out


VARIANTS = [  # (label, predicate on the task's inputs)
    ("baseline: cylinder mass and inertia, dt = t_c/50, unclipped, drop gap 1 d_L", {}),
    ("mass and inertia of the sum of spheres (MercuryDPM's clump tool)", {"mass_sum_of_spheres": 1, "inertia_sum_of_spheres": 1}),
    ("mass of the sum of spheres, cylinder inertia", {"mass_sum_of_spheres": 1, "inertia_sum_of_spheres": 0}),
    ("cylinder mass, inertia of the sum of spheres", {"mass_sum_of_spheres": 0, "inertia_sum_of_spheres": 1}),
    ("dt = t_c/100", {"dt_fraction": 0.01}),
    ("force clipped at zero", {"clip_attractive": 1}),
    ("dropped from 3 d_L above the bed", {"drop_gap_d_L": 3}),
]
DEFAULTS = {"mass_sum_of_spheres": 0, "inertia_sum_of_spheres": 0, "dt_fraction": 0.02, "clip_attractive": 0,
            "drop_gap_d_L": 1}


def sensitivity_section(sdir):
    out = []
    if not sdir or not os.path.isdir(sdir):
        return ["(no sensitivity stores: run scripts/sensitivity.sh)"]

    def tasks_of(name):
        store = os.path.join(sdir, name + ".h5")
        tab = os.path.join(sdir, name, "tasks.csv")
        if not (os.path.exists(store) and os.path.exists(tab)):
            return None, None, None
        with h5py.File(store, "r") as f:
            T = f["tasks"]
            inputs = [{k: float(T[k][i]) for k in DEFAULTS} for i in range(len(T["R"]))]
            vz = mean_vz(f)
        for r in (rows := read_csv(tab)):
            r["vz_perc"] = vz[int(num(r, "row"))]
        return rows, inputs, bed_stats(store)

    rows = []
    tab, inputs, bed = tasks_of("default_bed")
    if tab is not None:
        by_row = {int(num(r, "row")): r for r in tab}
        for label, want in VARIANTS:
            full = dict(DEFAULTS, **want)
            for kind, sel in (("rods L* = 0.43, n = 5", lambda r: int(num(r, "n")) == 5),
                              ("spheres R = 7", lambda r: int(num(r, "n")) == 1 and same(num(r, "R"), 7))):
                for i, inp in enumerate(inputs):
                    r = by_row.get(i)
                    if r is None or not sel(r):
                        continue
                    if all(abs(inp[k] - v) < 1e-9 for k, v in full.items()):
                        rows.append((label, kind, pm(num(r, "vp_V"), num(r, "vp_err_V")), "%.3f" % r["vz_perc"],
                                     "%s (%.3f)" % (r["regime"], num(r, "arrested_fraction")), "default bed"))
        for d, label in (("default_bed_skip5", "fit from 5 T after entry (default 2 T)"),
                         ("default_bed_frac30", "fit bins of at least 30% of the entered rods (default 10%)")):
            p = os.path.join(sdir, d, "tasks.csv")
            if not os.path.exists(p):
                continue
            for r in read_csv(p):
                if int(num(r, "row")) in (0, 7):
                    kind = "rods L* = 0.43, n = 5" if int(num(r, "n")) == 5 else "spheres R = 7"
                    rows.append((label, kind, pm(num(r, "vp_V"), num(r, "vp_err_V")), "(same samples)", r["regime"], "default bed"))
    beds = [("default_bed", "default protocol", bed)] if bed else []
    for name, label in (("bed_no_relax", "no relaxation stages"), ("bed_boundary_only", "boundary-only scaling"),
                        ("bed_strong_drag", "background drag gamma_b = gamma_n")):
        tab, inputs, bst = tasks_of(name)
        if tab is None:
            continue
        beds.append((name, label, bst))
        for r in tab:
            kind = ("rods L* = 0.43, n = 5" if int(num(r, "n")) == 5 else "spheres R = %g" % num(r, "R"))
            rows.append(("bed: " + label, kind, pm(num(r, "vp_V"), num(r, "vp_err_V")), "%.3f" % r["vz_perc"],
                         "%s (%.3f)" % (r["regime"], num(r, "arrested_fraction")), name))
    if tab is not None or rows:
        out.append("| variant | particles | v_p~ (slope of z_bar) | mean -v_z~ of percolating samples | regime (arrested fraction) | bed |")
        out.append("|---|---|---|---|---|---|")
        out.extend("| %s | %s | %s | %s | %s | %s |" % r for r in rows)
        out.append("")
        out.append("Beds of the study (seed 1, 3000 spheres):")
        out.append("")
        out.append("| bed | protocol | phi | g(r) peak [d_L] | median nearest-neighbour distance [d_L] | largest overlap [d_L] |")
        out.append("|---|---|---|---|---|---|")
        for name, label, b in beds:
            out.append("| %s | %s | %.4f | %.3f | %.4f | %.2g |" % (name, label, b["phi"], b["g_peak_r"], b["median_nn"], b["max_overlap"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--validation", required=True)
    ap.add_argument("--sensitivity")
    ap.add_argument("--figures", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--trapping-sensitivity", help="out/sensitivity_trapping (its table.md)")
    ap.add_argument("--rodperc", help="the binary, for each bed's narrowest throat (rodperc pores)")
    a = ap.parse_args()
    val, bed, figs = validation_section(a.validation, a.figures)
    sens = sensitivity_section(a.sensitivity)
    beds = five_beds_section(a.validation, a.rodperc)
    tsens = ["(not run: scripts/sensitivity_trapping.sh)"]
    if a.trapping_sensitivity and os.path.exists(os.path.join(a.trapping_sensitivity, "table.md")):
        with open(os.path.join(a.trapping_sensitivity, "table.md")) as fh:
            tsens = fh.read().strip().splitlines()
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "validation_notes.md")) as fh:
        notes = fh.read()
    rel = os.path.relpath(a.figures, os.path.dirname(os.path.abspath(a.out)))
    lines = ["# Validation against the paper", "",
             "Generated by `scripts/validation.sh` (`analysis/validation_report.py`) at commit %s; validation tasks "
             "computed by rodperc %s (see Provenance below). Campaign: `sweeps/validation.json` (500 rods per task and bed, "
             "100 T, five beds of the paper's protocol, seeds 1-5, pooled per (R, L*)); definitions: docs/physics.md "
             "and docs/index.md. Errors are one standard error: the within-bed error (jackknife over rods for v_p and "
             "s_d; the fit covariance for lambda, L*_c and c) or the delete-one-bed jackknife over the five beds, "
             "whichever is larger (docs/index.md, Errors at a glance); the bed row below is bed 1." % (
                 git_head(), bed["code_version"]), "",
             "## The paper's targets", ""] + val + ["", "## Figures", ""]
    lines += ["![%s](%s/%s)" % (f[:-4], rel, f) for f in figs]
    lines += ["", "## Five beds: trapping, its estimators and the sphere threshold", ""] + beds
    lines += ["", "## What moves L*_c and c: trapping sensitivity at R = 7", "",
              "`scripts/sensitivity_trapping.sh`: bed 1, 500 rods per task, 100 T unless the variant says otherwise "
              "(`sweeps/sensitivity_trapping/`); within-bed errors (one bed).", ""] + tsens
    lines += ["", "## Why v_p at L* = 0.43 is below 0.28: sensitivity", "",
              "`scripts/sensitivity.sh`: 500 rods per task, 60 T, seed 1 (`sweeps/sensitivity/`).", ""] + sens
    lines += ["", notes.strip(), ""]
    with open(a.out, "w") as fh:
        fh.write("\n".join(lines))
    print("validation report: %s" % a.out)


if __name__ == "__main__":
    main()
