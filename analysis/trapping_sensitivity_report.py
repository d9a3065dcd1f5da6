#!/usr/bin/python3
"""The trapping sensitivity table (scripts/sensitivity_trapping.sh): one row per variant of
sweeps/sensitivity_trapping/, from the index CSV that `rodperc index --csv` wrote into
DIR/<variant>/index/.

    /usr/bin/python3 analysis/trapping_sensitivity_report.py out/sensitivity_trapping > table.md

Columns: L*_c and c of the index's fit (censored lambda, every trapping and undecided point,
weighted) with chi2/dof; the same the paper's way (its estimator on its grid, unweighted); the
free exponent nu; lambda (censored) and lambda_paper at L* = 0.54, 0.71 and 1. A variant whose
grid has too few points says so in its row. Every number comes from those files.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from validation_report import num, pm, read_csv  # noqa: E402

ORDER = ["default", "t200", "t400", "mass_spheres", "drop_low", "drop5", "trap_half", "trap_double", "dt_half",
         "n5000", "bed_boundary_only"]


def rows(path):
    return read_csv(path) if os.path.exists(path) else []


def at(G, L, col, err):
    for g in G:
        if abs(num(g, "R") - 7) < 1e-9 and abs(num(g, "Lstar") - L) < 6e-3:
            return pm(num(g, col), num(g, err), 1)
    return "-"


def main():
    base = sys.argv[1]
    print("| variant | L*_c | c | chi2/dof | L*_c (paper's way) | c (paper's way) | L*_c, c (instantaneous criterion) | nu | "
          "lambda 0.54 / 0.71 / 1 [d_L] | lambda_paper 0.54 / 0.71 / 1 [d_L] | lambda_inst 0.54 / 0.71 / 1 [d_L] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    names = [n for n in ORDER if os.path.isdir(os.path.join(base, n))]
    names += sorted(n for n in os.listdir(base) if os.path.isdir(os.path.join(base, n)) and n not in ORDER)
    for n in names:
        ix = os.path.join(base, n, "index")
        G, C = rows(os.path.join(ix, "groups.csv")), rows(os.path.join(ix, "critical.csv"))
        c = next((r for r in C if abs(num(r, "R") - 7) < 1e-9), {})
        if not G:
            print("| %s | (not run) |||||||| " % n)
            continue
        lam = " / ".join(at(G, L, "lambda_d_L", "lambda_err_d_L") for L in (0.54, 0.71, 1.0))
        lamp = " / ".join(at(G, L, "lambda_paper_d_L", "lambda_paper_err_d_L") for L in (0.54, 0.71, 1.0))
        lami = " / ".join(at(G, L, "lambda_inst_d_L", "lambda_inst_err_d_L") for L in (0.54, 0.71, 1.0))
        inst = "%s, %s" % (pm(num(c, "Lstar_c_inst"), num(c, "Lstar_c_inst_err")), pm(num(c, "c_inst"), num(c, "c_inst_err"), 2))
        lc = pm(num(c, "Lstar_c"), num(c, "Lstar_c_err")) if c else "-"
        if c and not math.isfinite(num(c, "Lstar_c")):
            lc = "- (%s)" % c.get("reason", "")
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            n, lc, pm(num(c, "c"), num(c, "c_err"), 2), pm(num(c, "chi2_dof"), math.nan, 1),
            pm(num(c, "Lstar_c_paper"), num(c, "Lstar_c_paper_err")), pm(num(c, "c_paper"), num(c, "c_paper_err"), 2),
            inst, pm(num(c, "nu"), num(c, "nu_err"), 2), lam, lamp, lami))


def surface_dead_zone(base, names):
    """The arrests of long rods near the surface, against the exponential through the origin that
    every estimator assumes: the share of rods arrested above 0.5 d_L, what that exponential
    predicts, and a shifted exponential 1 - exp(-(D - D0)/lambda0) fitted the paper's way."""
    import h5py
    import numpy as np
    from scipy.optimize import curve_fit
    print("")
    print("| variant | L* | arrested above 0.5 d_L (exponential through 0 predicts) | lambda through 0 | "
          "shifted: lambda0, offset D0 [d_L] | paper's law |")
    print("|---|---|---|---|---|---|")
    for n in names:
        store = os.path.join(base, n, "campaign.h5")
        if not os.path.exists(store):
            continue
        with h5py.File(store, "r") as f:
            T, R = f["tasks"], f["rods"]
            A, Rr, off, cnt = T["A"][()], T["R"][()], T["rod_offset"][()], T["n_rods"][()]
            done = f["tasks/status"][()] if "status" in T else None
            for i in range(len(A)):
                L = A[i] / Rr[i]
                if abs(Rr[i] - 7) > 1e-9 or min(abs(L - 0.86), abs(L - 1.0)) > 6e-3:
                    continue
                s = slice(int(off[i]), int(off[i] + cnt[i]))
                ar = R["arrested"][s] == 1
                d = np.sort(np.maximum(R["arrest_depth_d_L"][s][ar], 0))
                N = int(cnt[i])
                if len(d) < 20:
                    continue
                F = (np.arange(len(d)) + 0.5) / N
                (l1,), _ = curve_fit(lambda x, l: 1 - np.exp(-x / l), d, F, p0=[3])
                (l0, d0), _ = curve_fit(lambda x, l, D: np.where(x > D, 1 - np.exp(-(x - D) / l), 0), d, F, p0=[3, 0.3])
                print("| %s | %.2f | %.3f (%.3f) | %.2f | %.2f, %.2f | %.2f |" % (
                    n, L, (d < 0.5).sum() / N, 1 - np.exp(-0.5 / l1), l1, l0, d0, 1.1 / (L - 0.52)))


if __name__ == "__main__":
    main()
    surface_dead_zone(sys.argv[1], [n for n in ORDER if os.path.isdir(os.path.join(sys.argv[1], n))])
