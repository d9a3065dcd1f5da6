#!/usr/bin/env bash
# More ranks than tasks: a sweep of 4 tasks (32 rods, 4 T each) at
# mpirun -n 2 (one worker: the tasks whole), -n 5 (4 workers, 4 tasks: whole) and -n 9 (8
# workers: split automatically into blocks). Prints the master's lines (units by kind, how many
# workers got any and the units per worker), the wall time, and whether the stores are equal
# (every dataset but wall_s, rank and attempts: the split changes no stored byte).
#   bench/blocks_busy.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/rodperc}
. bench/campaign_env.sh
cat >"$d/four.json" <<'JSON'
{"rodperc_sweep": 1, "name": "four", "bed": {"n_bed": 400},
 "run": {"n_rods": 32, "t_end_T": 4, "trace_rods": 2},
 "grid": {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "seeds": {"count": 2, "first": 1}}}
JSON
for np in 2 5 9; do
  t0=$EPOCHREALTIME
  mpirun --oversubscribe -n "$np" "$BIN" sweep "$d/four.json" --store "$d/s$np.h5" 2>"$d/err" >/dev/null ||
    { cat "$d/err"; exit 1; }
  total=$(/usr/bin/python3 -c "print('%.2f' % ($EPOCHREALTIME - $t0))")
  echo "-n $np ($((np - 1)) workers): mpirun total $total s"
  grep -E 'blocks of rods|master' "$d/err" | sed 's/^rodperc sweep: /  /'
done
/usr/bin/python3 - "$d" <<'PY'
import sys
sys.path.insert(0, "tests/py")
import campaign_util as cu
d = sys.argv[1]
ref = cu.datasets(d + "/s2.h5")
for n in (5, 9):
    print("store of -n %d equals -n 2: %s" % (n, cu.datasets("%s/s%d.h5" % (d, n)) == ref))
PY
