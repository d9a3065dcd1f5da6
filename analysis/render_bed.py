#!/usr/bin/python3
"""A picture like Fig. 1(b) of the paper: the frozen bed with the rods above it at t = 0.

    analysis/render_bed.py STORE [--task ID] --out bed.png [--rodperc BIN]
    analysis/render_bed.py --vtk DIR --out bed.png          (a folder from rodperc export)

With a store, it runs `rodperc export STORE --task ID --vtk TMP --frames 1` (the t = 0 frame,
which is exact: the initial state is recomputed from the seed) and draws that. Orthographic
view, spheres drawn back to front (painter's algorithm) with depth shading; matplotlib (Agg)
and numpy only.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def read_vtp(path):
    """The PolyData of a .vtp written by rodperc export: points, point/cell arrays, cells."""
    root = ET.parse(path).getroot()
    piece = root.find("PolyData/Piece")
    out = {"n_points": int(piece.get("NumberOfPoints")), "n_verts": int(piece.get("NumberOfVerts")),
           "n_lines": int(piece.get("NumberOfLines")), "point_data": {}, "cell_data": {}, "field_data": {}}

    def arr(e):
        return np.array(e.text.split(), dtype=float) if e.text and e.text.strip() else np.zeros(0)

    out["points"] = arr(piece.find("Points/DataArray")).reshape(-1, 3)
    for e in piece.findall("PointData/DataArray"):
        out["point_data"][e.get("Name")] = arr(e)
    for e in piece.findall("CellData/DataArray"):
        out["cell_data"][e.get("Name")] = arr(e)
    for e in root.findall("PolyData/FieldData/DataArray"):
        out["field_data"][e.get("Name")] = arr(e)
    cells = piece.find("Lines") if out["n_lines"] else piece.find("Verts")
    if cells is not None:
        for e in cells.findall("DataArray"):
            out[e.get("Name")] = arr(e).astype(int)
    return out


def find_rodperc(given=None):
    for c in [given, os.environ.get("RODPERC_BIN"),
              os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "rodperc"),
              shutil.which("rodperc")]:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


def export_t0(store, task, rodperc, outdir):
    cmd = [rodperc, "export", store, "--vtk", outdir, "--frames", "1"]
    if task is not None:
        cmd += ["--task", str(task)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("rodperc export failed: " + (r.stderr.strip() or r.stdout.strip()))


def render(bed, rods, out, title="", caption="", azim=-58.0, elev=22.0, dpi=None):
    """bed, rods: read_vtp results (bed spheres; rods at t = 0). Writes `out` (PNG or PDF)."""
    a, e = np.radians(azim), np.radians(elev)
    fwd = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])  # towards the viewer
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    up = np.cross(fwd, right)
    pts = [bed["points"], rods["points"]]
    dia = [bed["point_data"]["diameter"], rods["point_data"]["diameter"]]
    kind = [np.zeros(len(pts[0]), int), np.ones(len(pts[1]), int)]
    P = np.vstack(pts)
    D = np.concatenate(dia)
    Kd = np.concatenate(kind)
    X, Y, depth = P @ right, P @ up, P @ fwd
    order = np.argsort(depth)
    dn = (depth - depth.min()) / max(np.ptp(depth), 1e-9)
    fig, ax = plt.subplots(figsize=(5.2, 6.4))
    patches, colours = [], []
    bed_rgb, rod_rgb = np.array([0.86, 0.86, 0.88]), np.array([0.16, 0.36, 0.85])
    for i in order:
        patches.append(Circle((X[i], Y[i]), 0.5 * D[i]))
        shade = 0.45 + 0.55 * dn[i]
        colours.append(np.append((rod_rgb if Kd[i] else bed_rgb) * shade, 1.0))
    pc = PatchCollection(patches, facecolors=colours, edgecolors=(0.2, 0.2, 0.25, 0.5), linewidths=0.15)
    ax.add_collection(pc)
    ax.set_xlim(X.min() - 1, X.max() + 1)
    ax.set_ylim(Y.min() - 1, Y.max() + 1)
    ax.set_aspect("equal")
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=9)
    if caption:
        fig.text(0.5, 0.01, caption, ha="center", va="bottom", fontsize=6, wrap=True)
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def render_store(store, out, task=None, rodperc=None, caption=""):
    rp = find_rodperc(rodperc)
    if rp is None:
        raise RuntimeError("rodperc binary not found (pass --rodperc BIN or set RODPERC_BIN)")
    tmp = tempfile.mkdtemp(prefix="rodperc_render_")
    try:
        export_t0(store, task, rp, tmp)
        return render_dir(tmp, out, caption=caption)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def render_dir(d, out, caption=""):
    bed = read_vtp(os.path.join(d, "bed.vtp"))
    frames = sorted(f for f in os.listdir(d) if f.startswith("rods_") and f.endswith(".vtp"))
    if not frames:
        raise RuntimeError("no rods_*.vtp in " + d)
    rods = read_vtp(os.path.join(d, frames[0]))
    n_rods = rods["n_lines"] or rods["n_verts"]
    title = "bed of %d spheres ($\\phi$ = 0.60) and %d rods at $t = 0$" % (bed["n_points"], n_rods)
    render(bed, rods, out, title=title, caption=caption)
    return bed["n_points"], n_rods


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store", nargs="?", help="rodperc store (HDF5)")
    ap.add_argument("--task", help="task id or row (not needed for a single-task store)")
    ap.add_argument("--vtk", help="a folder written by rodperc export (instead of a store)")
    ap.add_argument("--out", required=True, help="output image (.png or .pdf)")
    ap.add_argument("--rodperc", help="the rodperc binary (default: $RODPERC_BIN, build/rodperc, PATH)")
    a = ap.parse_args(argv)
    if bool(a.store) == bool(a.vtk):
        ap.error("give a STORE or --vtk DIR")
    try:
        if a.vtk:
            nb, nr = render_dir(a.vtk, a.out)
        else:
            nb, nr = render_store(a.store, a.out, a.task, a.rodperc,
                                  caption="%s, task %s" % (os.path.basename(a.store), a.task or "0"))
    except (RuntimeError, OSError, ET.ParseError) as e:
        print("render_bed: " + str(e), file=sys.stderr)
        return 1
    print("render_bed: wrote %s (%d bed spheres, %d rods)" % (a.out, nb, nr))
    return 0


if __name__ == "__main__":
    sys.exit(main())
