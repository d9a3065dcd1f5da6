#!/usr/bin/env bash
# Interleaved A/B of the DEM step: two bench_dem binaries (e.g. a build of the previous main and
# of this tree), run alternately REPEATS times on the same machine in one go, so that the load
# of a shared machine falls on both alike. Prints the median ns per rod-step of each case and
# the ratios bench/RESULTS.md reports:
#   bench/ab_step.sh OLD_BENCH_DEM NEW_BENCH_DEM [REPEATS] [RODS] [T_END]
# Cases: frictionless Hooke (old and new), friction mu = 0.3 (old and new), Hertz (new),
# at (R = 7, L* = 0.43, n = 5) and (R = 7, L* = 1, n = 11), as bench_dem prints them.
set -euo pipefail
OLD=$1
NEW=$2
REPEATS=${3:-5}
RODS=${4:-400}
T_END=${5:-2}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
for r in $(seq "$REPEATS"); do
  "$OLD" "$RODS" "$T_END" 3000 0 >> "$OUT/old_hooke"
  "$NEW" "$RODS" "$T_END" 3000 0 hooke >> "$OUT/new_hooke"
  "$OLD" "$RODS" "$T_END" 3000 0.3 >> "$OUT/old_friction"
  "$NEW" "$RODS" "$T_END" 3000 0.3 hooke >> "$OUT/new_friction"
  "$NEW" "$RODS" "$T_END" 3000 0 hertz >> "$OUT/new_hertz"
  "$NEW" "$RODS" "$T_END" 3000 0.3 hertz >> "$OUT/new_hertz_friction"
done
/usr/bin/python3 - "$OUT" <<'PY'
import os, re, statistics, sys
d = sys.argv[1]
med = {}
for name in sorted(os.listdir(d)):
    for n in (5, 11):
        xs = [float(m.group(1)) for line in open(os.path.join(d, name))
              if f" n={n} " in line for m in [re.search(r"([0-9.]+) ns/rod-step", line)] if m]
        med[name, n] = statistics.median(xs)
        print(f"{name:20s} n={n:2d}: median {med[name, n]:7.2f} ns/rod-step over {len(xs)} runs")
for n in (5, 11):
    print(f"n={n}: new/old frictionless {med['new_hooke', n] / med['old_hooke', n]:.3f}, "
          f"friction old/new {med['old_friction', n] / med['new_friction', n]:.2f}x faster, "
          f"Hertz/Hooke {med['new_hertz', n] / med['new_hooke', n]:.3f}, "
          f"Hertz/Hooke with friction {med['new_hertz_friction', n] / med['new_friction', n]:.3f}")
PY
