#!/usr/bin/env bash
# The master's ceiling: a sweep of TASKS tasks of negligible cost (1 rod,
# t_end_T = 0.001, i.e. 20 steps, on a 300-sphere bed) at mpirun -n 3, 8 and 16, oversubscribed.
# Prints, from the master's own line ("rodperc sweep: master: ..."): the assignments per second
# it sustained (dispatch loop wall time) and its CPU time per assignment. The ceiling of the
# master alone is 1 / (CPU per assignment); what the run sustains here is bounded by the
# workers' per-task overhead (bed lookup, HDF5 writes of the task's rows, checksums) on 2
# shared cores, not by the master, when the master's CPU is a small part of the loop's wall time.
#   bench/master_ceiling.sh [BIN] [TASKS=2000]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/rodperc}
TASKS=${2:-2000}
. bench/campaign_env.sh
/usr/bin/python3 - "$d/tiny.json" "$TASKS" <<'PY'
import json, sys
n = int(sys.argv[2])
# Distinct tasks: L* from 0.2 to 0.6 in steps of 1e-4, then the next n (R = 7, n = 5, 6, ...,
# one seed: one bed).
tasks = [{"R": 7, "Lstar": round(0.2 + 1e-4 * (i % 4000), 6), "n": 5 + i // 4000, "seed": 1} for i in range(n)]
json.dump({"name": "tiny-tasks", "bed": {"n_bed": 300},
           "run": {"n_rods": 1, "t_end_T": 0.001, "sample_dt_T": 0.001}, "tasks": tasks},
          open(sys.argv[1], "w"))
PY
"$BIN" plan "$d/tiny.json" --rate 20 | sed -n '1p;/store:/p'
for np in 3 8 16; do
  rm -f "$d/s.h5"
  t0=$EPOCHREALTIME
  mpirun --oversubscribe -n "$np" "$BIN" sweep "$d/tiny.json" --store "$d/s.h5" 2>"$d/err" >/dev/null ||
    { cat "$d/err"; exit 1; }
  total=$(/usr/bin/python3 -c "print('%.2f' % ($EPOCHREALTIME - $t0))")
  echo "-n $np ($((np - 1)) workers): mpirun total $total s"
  grep 'master' "$d/err" | sed 's/^rodperc sweep: /  /'
  grep -c '' /proc/loadavg >/dev/null && echo "  load average: $(cut -d' ' -f1-3 /proc/loadavg)"
done
