"""The command line: reads the store, draws every registered figure (or those of --only), and
writes figures.txt and unsupported.txt."""
import argparse
import os
import sys
import traceback

import matplotlib.pyplot as plt
from rodperc import h5 as rodperc_h5  # the package analysis/rodperc

from .context import FIGURES, Ctx, Unsupported

DESCRIPTION = "Every figure of the paper that a rodperc store supports, as PNG and PDF."


def main(argv=None):
    ap = argparse.ArgumentParser(description=DESCRIPTION)
    ap.add_argument("store", help="rodperc store (HDF5), indexed with rodperc index")
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--R", type=float, help="size ratio of the single-R figures (default: 7 when present)")
    ap.add_argument("--rodperc", help="rodperc binary for fig01b (default: $RODPERC_BIN, build/rodperc, PATH)")
    ap.add_argument("--mu", type=float,
                    help="friction coefficient of the paper's figures (default: 0 when the index has it, "
                         "else its smallest; the index never pools two mu)")
    ap.add_argument("--only", help="comma-separated figure ids to draw")
    ap.add_argument("--dpi", type=float, default=150, help="resolution of the PNG files [default: 150]")
    a = ap.parse_args(argv)
    plt.rcParams["savefig.dpi"] = a.dpi
    try:
        store = rodperc_h5.Store(a.store)
    except (OSError, ValueError) as e:
        print("figures: cannot read %s: %s" % (a.store, e), file=sys.stderr)
        return 2
    try:
        c = Ctx(store, a.out, a.R, a.rodperc, a.mu)
    except ValueError as e:
        print("figures: %s: --mu: %s" % (a.store, e), file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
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
    print("figures: %s -> %s: %d written, %d unsupported%s; the paper's figures at mu = %s" % (
        store.name, a.out, len(c.written), len(c.unsupported), ", %d FAILED" % len(failed) if failed else "",
        "%g" % c.mu))
    for fid, paths in c.written:
        print("  wrote %s (%s)" % (fid, ", ".join(os.path.basename(p) for p in paths)))
    for fid, what, why in c.unsupported:
        print("  unsupported %s (%s): %s" % (fid, what, why))
    for fid, why in failed:
        print("  FAILED %s: %s" % (fid, why))
    store.close()
    return 1 if failed else 0
