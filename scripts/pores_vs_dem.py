#!/usr/bin/python3
"""The pore network's prediction beside the DEM, for a sphere sweep (docs/PORES.md).

    /usr/bin/python3 scripts/pores_vs_dem.py STORE [--out DIR] [--markdown]

STORE is a finished campaign of spheres (sweeps/sphere_threshold.json) after
    rodperc index STORE
    rodperc pores STORE --write --trap-R 5.5:7:0.1
Prints, per R: the DEM's arrested fraction (trapped or caged), its trapped fraction and lambda (pooled over seeds, /index/groups), the
range of the geometric threshold R_perc over the beds, and the downward walk's stopped fraction
and lambda_ml (means over the beds); per bed: R_perc, mean-pore size ratio, narrow throats. With
--out, draws figP1_throat_sizes and figP2_trapping_predicted there (analysis/figures.py).
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "analysis"))
import pores_figures  # noqa: E402
import rodperc_h5  # noqa: E402


def f(x, spec="%.3f"):
    return "-" if x != x else ("inf" if x == float("inf") else spec % x)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store")
    ap.add_argument("--out", help="folder for the two figures")
    ap.add_argument("--markdown", action="store_true", help="tables as Markdown (for docs/PORES.md)")
    a = ap.parse_args(argv)
    s = rodperc_h5.Store(a.store)
    if s.index is None:
        print("pores_vs_dem: %s has no /index (run: rodperc index %s)" % (a.store, a.store), file=sys.stderr)
        return 2
    rows, P = pores_figures.comparison(s)
    if not P:
        print("pores_vs_dem: no bed of %s has a pore network (run: rodperc pores %s --write)" % (a.store, a.store),
              file=sys.stderr)
        return 2
    sep = " | " if a.markdown else "  "
    head = ["R", "tasks", "rods", "DEM arrested", "DEM trapped", "DEM lambda/d_L", "R_perc (beds)", "walk stopped", "walk lambda/d_L"]
    lines = [head]
    for r in rows:
        lines.append(["%.2f" % r["R"], str(r["tasks"]), str(r["rods"]),
                      "%s +- %s" % (f(r["dem_frac"]), f(r["dem_frac_err"])), f(r["dem_trapped"]),
                      "%s +- %s" % (f(r["dem_lambda"], "%.2f"), f(r["dem_lambda_err"], "%.2f")),
                      "%s-%s" % (f(r["R_perc_min"]), f(r["R_perc_max"])),
                      "%s +- %s" % (f(r["walk_frac"]), f(r["walk_frac_sd"])), f(r["walk_lambda"], "%.2f")])
    beds = [["bed", "pores", "throats", "R_perc", "d_max/d_L", "mean pore ratio", "median throat ratio",
             "narrow throats", "max overlap/d_L"]]
    for b, p in sorted(P.items()):
        beds.append([b, str(p["n_pores"]), str(p["n_throats"]), f(float(p["R_perc"])), f(float(p["d_max_d_L"]), "%.4f"),
                     f(float(p["mean_pore_size_ratio"])), f(float(p["median_throat_size_ratio"])),
                     str(p["narrow_throats"]), f(float(p["max_overlap_d_L"]), "%.2g")])
    for table in (lines, beds):
        for i, row in enumerate(table):
            print(("| " + sep.join(row) + " |") if a.markdown else sep.join(row))
            if a.markdown and i == 0:
                print("|" + "|".join(["---"] * len(row)) + "|")
        print()
    if a.out:
        import figures
        s.close()
        return figures.main([a.store, "--out", a.out, "--only", "figP1_throat_sizes,figP2_trapping_predicted"])
    s.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
