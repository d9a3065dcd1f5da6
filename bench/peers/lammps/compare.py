"""Costs and physics of rodperc against LAMMPS, from the files run.sh leaves in WORK.

    /usr/bin/python3 compare.py WORK [--clock cpu|wall]

The ratio printed last is of the median costs in CPU time by default: on a shared machine the
wall time also counts the time slices that other processes take (LAMMPS prints it as "% CPU
use" under its Loop time; CPU time = Loop time * that fraction). --clock wall uses the Loop time
and rodperc's wall time instead. Both are printed.

WORK/<case>/info.txt           scales and parameters (bench_peer_lammps prepare)
WORK/<case>/lmp_<rep>.log      LAMMPS logs ("Loop time of ...")
WORK/<case>/lmp_dump_1.txt     compute rigid/local of the first LAMMPS repeat, every sample
WORK/<case>/rp_<rep>.out       "rodperc_ns_per_rod_step X ..." of each rodperc repeat
WORK/<case>/rp_vz.txt, rp_z.txt  rodperc's trajectory samples (rods x samples, V and d_L)

Physics, over the window (samples 1..m, i.e. every `sample` steps after the common start):
  mean v_z: mean over rods of each rod's time average, error = std / sqrt(N);
  stalled:  fraction of rods with |v_z| < 2.2e-2 V at the end, error = sqrt(p (1 - p) / N);
  mean depth gained: -(z_end - z_start), error as for v_z.
They agree when the difference is within 2 combined standard errors (the two runs start from
the same states, so this is conservative; the paired error of the per-rod difference is
printed too). Prints a table, then exactly one last line
  speedup vs lammps per rod-step: n=5 X.X, n=11 Y.Y
and exits 1 if any physics comparison fails.
"""
import glob
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import lmpdump  # noqa: E402

STALL_V = 2.2e-2
AGREE_SIGMA = 2.0


def read_info(path):
    info = {}
    for line in open(path):
        if " = " in line:
            k, v = line.strip().split(" = ", 1)
            try:
                info[k] = float(v)
            except ValueError:  # a word, e.g. contact = hertz
                info[k] = v
    return info


def by_repeat(pattern):
    """Files name_<rep>.ext in repeat order."""
    files = glob.glob(pattern)
    return sorted(files, key=lambda p: int(re.search(r"_(\d+)\.[a-z]+$", p).group(1)))


def rodperc_times(case_dir):
    """[(wall, cpu)] ns per rod-step, one per repeat."""
    out = []
    for p in by_repeat(os.path.join(case_dir, "rp_*.out")):
        text = open(p).read()
        w = re.search(r"rodperc_ns_per_rod_step ([0-9.eE+-]+)", text)
        c = re.search(r"rodperc_cpu_ns_per_rod_step ([0-9.eE+-]+)", text)
        if w and c:
            out.append((float(w.group(1)), float(c.group(1))))
    return out


def lammps_times(case_dir, rods):
    """[(wall, cpu)] ns per rod-step, one per repeat."""
    out = []
    for p in by_repeat(os.path.join(case_dir, "lmp_*.log")):
        wall, cpu, steps, _ = lmpdump.loop_time(p)
        out.append((wall / (steps * rods) * 1e9, cpu / (steps * rods) * 1e9))
    return out


def physics(vz, z):
    """vz, z: rods x samples (sample 0 = the common start)."""
    n = vz.shape[0]
    per_rod = vz[:, 1:].mean(axis=1)
    stalled = (np.abs(vz[:, -1]) < STALL_V).astype(float)
    depth = -(z[:, -1] - z[:, 0])
    return {
        "mean v_z [V]": (per_rod.mean(), per_rod.std(ddof=1) / np.sqrt(n), per_rod),
        "stalled fraction": (stalled.mean(), np.sqrt(max(stalled.mean() * (1 - stalled.mean()), 1.0 / n) / n), stalled),
        "depth gained [d_L]": (depth.mean(), depth.std(ddof=1) / np.sqrt(n), depth),
    }


def main(work, clock):
    speedups, results = {}, {}
    ok = True
    for case in ("n5", "n11"):
        d = os.path.join(work, case)
        info = read_info(os.path.join(d, "info.txt"))
        rods = int(info["rods"])
        V, dL = info["V_cm_s"], info["d_L_cm"]
        t_rp, t_lmp = rodperc_times(d), lammps_times(d, rods)
        if not t_rp or not t_lmp:
            raise SystemExit("missing timings in " + d)
        med = {}
        for ci, clk in enumerate(("wall", "cpu")):
            rp = [t[ci] for t in t_rp]
            lm = [t[ci] for t in t_lmp]
            med[clk] = (float(np.median(rp)), float(np.median(lm)), rp, lm)
        med_rp, med_lmp = med[clock][0], med[clock][1]
        speedups[case] = med_lmp / med_rp
        results[case] = {clk: (v[0], v[1], v[1] / v[0]) for clk, v in med.items()}

        frames = lmpdump.read_dump_local(os.path.join(d, "lmp_dump_1.txt"))
        steps = sorted(frames)
        lvz = np.array([frames[s][:, 5] for s in steps]).T / V
        lz = np.array([frames[s][:, 2] for s in steps]).T / dL
        rvz, rz = np.loadtxt(os.path.join(d, "rp_vz.txt"), ndmin=2), np.loadtxt(os.path.join(d, "rp_z.txt"), ndmin=2)
        if lvz.shape != rvz.shape:
            raise SystemExit(f"{case}: LAMMPS samples {lvz.shape} != rodperc samples {rvz.shape}")
        start_dz = np.abs(lz[:, 0] - rz[:, 0]).max()

        print(f"R = {info['R']:g}, L* = {info['Lstar']:g}, n = {int(info['n'])}: {rods} rods, {steps[-1]} steps "
              f"({steps[-1] * info['dt_T']:.3f} T) from the same state (start |dz| <= {start_dz:.1e} d_L)")
        for clk in ("cpu", "wall"):
            m_rp, m_lmp, rp, lm = med[clk]
            k = min(len(rp), len(lm))
            what = "CPU time" if clk == "cpu" else "wall time (LAMMPS: Loop time)"
            print(f"  cost [ns/rod-step], {what}{'  <- used for the ratio' if clk == clock else ''}")
            print(f"      rodperc {m_rp:8.2f}  (repeats: {', '.join(f'{x:.2f}' for x in rp)})")
            print(f"      LAMMPS  {m_lmp:8.1f}  (repeats: {', '.join(f'{x:.1f}' for x in lm)})")
            print(f"      ratio   {m_lmp / m_rp:8.1f}  (of the medians; repeat by repeat: "
                  f"{', '.join(f'{lm[i] / rp[i]:.1f}' for i in range(k))}; of the minima: {min(lm) / min(rp):.1f})")
        pr, pl = physics(rvz, rz), physics(lvz, lz)
        for key in pr:
            (a, ea, va), (b, eb, vb) = pr[key], pl[key]
            comb = float(np.hypot(ea, eb))
            diff = a - b
            paired = (va - vb).std(ddof=1) / np.sqrt(rods)
            agree = abs(diff) <= AGREE_SIGMA * comb
            ok = ok and agree
            print(f"  {key:20s} rodperc {a:+.5f} +- {ea:.5f}   LAMMPS {b:+.5f} +- {eb:.5f}   "
                  f"diff {diff:+.5f} = {diff / comb if comb > 0 else 0:+.2f} sigma (paired error {paired:.5f})"
                  f"  {'agree' if agree else 'DISAGREE'}")
        same = np.abs(rvz - lvz)
        print(f"  per-rod |v_z| difference [V]: median {np.median(same[:, -1]):.2e}, "
              f"rods within 1e-3 V at the end: {(same[:, -1] < 1e-3).mean() * 100:.0f}%")
    print("physics: " + ("agree within statistical errors" if ok else "DISAGREE (see above)"))
    for clk in ("cpu", "wall"):
        print(f"{clk:4s} ns/rod-step: " + "; ".join(
            f"{c}: rodperc {results[c][clk][0]:.2f}, LAMMPS {results[c][clk][1]:.1f}, ratio {results[c][clk][2]:.1f}"
            for c in ("n5", "n11")))
    print(f"speedup vs lammps per rod-step: n=5 {speedups['n5']:.1f}, n=11 {speedups['n11']:.1f}")
    return 0 if ok else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    clock = "cpu"
    if len(args) == 3 and args[1] == "--clock" and args[2] in ("cpu", "wall"):
        clock = args[2]
    elif len(args) != 1:
        raise SystemExit(__doc__)
    sys.exit(main(args[0], clock))
