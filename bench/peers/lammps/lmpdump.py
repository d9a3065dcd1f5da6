"""Reading LAMMPS output for the peer harness (numpy only)."""
import re

import numpy as np


def read_dump_local(path):
    """dump local of compute rigid/local (mol xu yu zu vx vy vz wx wy wz): dict step -> array
    (rods x 9) sorted by molecule ID (rod index + 1)."""
    frames = {}
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            j = i + 4
            while not lines[j].startswith("ITEM: ENTRIES"):
                j += 1
            rows = np.array([[float(x) for x in lines[j + 1 + k].split()] for k in range(n)])
            rows = rows[np.argsort(rows[:, 1])]
            frames[step] = rows[:, 2:]
            i = j + 1 + n
        else:
            i += 1
    return frames


def loop_time(log_path):
    """(wall seconds, CPU seconds, steps, atoms) from 'Loop time of X on P procs for N steps with
    M atoms' and the 'Y% CPU use with ...' line that follows it (CPU = X * Y / 100)."""
    with open(log_path) as f:
        text = f.read()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if not m:
        raise RuntimeError("no Loop time in " + log_path)
    c = re.search(r"([0-9.]+)% CPU use", text[m.end():])
    wall = float(m.group(1))
    cpu = wall * float(c.group(1)) / 100.0 if c else float("nan")
    return wall, cpu, int(m.group(3)), int(m.group(4))
