#!/usr/bin/env bash
# How cost grows: prints the tables of bench/RESULTS.md, "How cost grows".
#   1. ns per rod-step vs bed size: 3000, 12000, 48000 spheres (the paper's bed tiled 2x2, 4x4
#      in x, y: same phi, same Lz), rods started inside the first tile (bench_scaling bed).
#   2. ns per rod-step vs the number of rods, 100 .. 10000 (bench_scaling rods).
#   3. ns per rod-step across the phases of a real drop (bench_scaling phases).
#   4. worker peak memory and store bytes per task vs rods and samples (rodperc plan --json,
#      the estimate sweep checks before it starts; no run).
#   5. with --callgrind: instructions per rod-step vs bed size (valgrind, load-independent):
#      40 rods, 3 T, n = 5, L* = 0.43, on the 3000 bed tiled 1x1, 2x2, 4x4 (about 2 minutes more).
# About 3 minutes on a shared 2-core machine.    bench/cost_scaling.sh [--callgrind] [BUILD_DIR=build]
set -euo pipefail
cd "$(dirname "$0")/.."
CG=0
if [ "${1:-}" = "--callgrind" ]; then CG=1; shift; fi
B=${1:-build}
"$B/bench/bench_scaling" bed 200 3 3
"$B/bench/bench_scaling" rods 1 2
"$B/bench/bench_scaling" phases 100
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
echo "# one task (R = 7, L* = 0.43), rodperc plan --json: store bytes and worker peak memory"
echo "| rods | t_end [T] | sample_dt [T] | samples per rod | trace_rods | store bytes per task | per rod | trajectories | worker peak memory |"
echo "|---|---|---|---|---|---|---|---|---|"
for cfg in "100 200 0.05 0" "1000 200 0.05 0" "10000 200 0.05 0" "1000 50 0.05 0" "1000 1000 0.05 0" \
           "1000 200 0.5 0" "1000 200 0.05 100"; do
  set -- $cfg
  /usr/bin/python3 - "$d/one.json" "$@" <<'PY'
import json, sys
rods, t_end, dt, trace = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
json.dump({"name": "one", "run": {"n_rods": rods, "t_end_T": t_end, "sample_dt_T": dt, "trace_rods": trace},
           "tasks": [{"R": 7, "Lstar": 0.43, "n": 5, "seed": 1}]}, open(sys.argv[1], "w"))
PY
  # The store of one task includes the sweep's fixed part (its bed, /meta): about 0.25 MB.
  "$B/rodperc" plan "$d/one.json" --json --rate 15 > "$d/p.json"
  /usr/bin/python3 - "$d/p.json" "$@" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
rods, t_end, dt, trace = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
samples = int(round(t_end / dt)) + 1
mb = lambda b: "%.2f MB" % (b / 1e6)
print("| %d | %g | %g | %d | %d | %s | %.0f B | %s | %s |" % (rods, t_end, dt, samples, trace, mb(p["store_bytes"]),
      p["store_bytes"] / rods, mb(p["store_trajectory_bytes"]), mb(p["worker_peak_memory_bytes"])))
PY
done
if [ "$CG" = 1 ]; then
  echo "# instructions per rod-step (callgrind, collection inside run_task only, its setup included)"
  echo "| spheres | rod-steps | instructions | per rod-step | vs 3000 |"
  echo "|---|---|---|---|---|"
  "$B/bench/bench_scaling" write-bed "$d/bed.txt"
  ref=""
  for k in 1 2 4; do
    valgrind --tool=callgrind --toggle-collect='*run_task*' --callgrind-out-file="$d/cg.out" \
      "$B/bench/bench_scaling" bed-one "$d/bed.txt" "$k" 40 3 > "$d/cg.run" 2> "$d/cg.log"
    ir=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$d/cg.log" | tail -1)
    rs=$(sed -n 's/.*rod_steps \([0-9]*\).*/\1/p' "$d/cg.run")
    sp=$(sed -n 's/spheres \([0-9]*\).*/\1/p' "$d/cg.run")
    per=$(awk -v a="$ir" -v b="$rs" 'BEGIN {printf "%.1f", a / b}')
    [ -n "$ref" ] || ref=$per
    echo "| $sp | $rs | $ir | $per | $(awk -v a="$per" -v b="$ref" 'BEGIN {printf "%.3f", a / b}') |"
  done
fi
