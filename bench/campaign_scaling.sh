#!/usr/bin/env bash
# Campaign throughput: the same sweep of many equal tasks with mpirun -n 2 (master + 1 worker)
# and -n 3 (master + 2 workers) on this machine; prints tasks per hour and their ratio, measured
# in one run (alternating, 2 repeats each, medians). The master sleeps while it waits, so with
# 2 cores the ratio should approach 2 (target: >= 1.8).
#   bench/campaign_scaling.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/rodperc}
. bench/campaign_env.sh
# 16 tasks of nearly equal cost (about a second each) on one small bed: R = 7, L* 0.30..0.45
# (passing rods, never frozen, so each task costs about the same number of rod-steps). The
# fixed costs (mpirun start, store creation, each worker building its bed replica) are paid
# once per run and count against the ratio.
/usr/bin/python3 - "$d/equal.json" <<'PY'
import json, sys
tasks = [{"R": 7, "Lstar": round(0.30 + 0.01 * i, 2), "n": 5, "seed": 1} for i in range(16)]
json.dump({"name": "equal-tasks", "bed": {"n_bed": 300}, "run": {"n_rods": 100, "t_end_T": 40},
           "tasks": tasks}, open(sys.argv[1], "w"))
PY
"$BIN" bed --seed 1 --n-bed 300 --out "$d/warm.h5" >/dev/null  # page cache, CPU frequency
run() {  # ranks -> seconds
  rm -f "$d/s.h5"
  local t0=$EPOCHREALTIME
  mpirun --oversubscribe -n "$1" "$BIN" sweep "$d/equal.json" --store "$d/s.h5" --quiet
  /usr/bin/python3 -c "print($EPOCHREALTIME - $t0)"
}
declare -a t2 t3
for rep in 1 2; do
  t2+=("$(run 2)")
  t3+=("$(run 3)")
done
/usr/bin/python3 - "${t2[@]}" "${t3[@]}" <<'PY'
import sys, statistics
v = [float(x) for x in sys.argv[1:]]
t2, t3 = statistics.median(v[:2]), statistics.median(v[2:])
print("mpirun -n 2: %.2f s for 16 tasks (%.0f tasks/h), runs %s" % (t2, 16 / t2 * 3600, v[:2]))
print("mpirun -n 3: %.2f s for 16 tasks (%.0f tasks/h), runs %s" % (t3, 16 / t3 * 3600, v[2:]))
print("throughput ratio -n 3 / -n 2: %.2f" % (t2 / t3))
PY
