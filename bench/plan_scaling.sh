#!/usr/bin/env bash
# How `rodperc plan` scales with the task count: one grid of k seeds (one task and one bed per
# seed: the case that was quadratic), k = 10^4, 10^5, 10^6 (the validator's largest "count").
# Prints a markdown table of wall time, CPU time and peak memory (/usr/bin/time -v), and what
# plan itself reports (its wall time and peak memory, its --json keys plan_seconds and
# plan_peak_memory_bytes). The rate is given (--rate 30), so nothing is measured by running
# rods, and the store's free space is checked in a temporary folder; nothing is written.
# About 30 s on a shared 2-core machine (most of it 10^6), 2.3 GB of memory at 10^6.
#   bench/plan_scaling.sh [BUILD_DIR=build] [COUNTS="10000 100000 1000000"]
# BUILD_DIR may also be a folder holding another rodperc binary (the baseline).
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
COUNTS=${2:-"10000 100000 1000000"}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
echo "# rodperc plan of one grid of k seeds (bed 30 spheres, 1 rod, 1 T), --rate 30; $(date -u +%F), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
echo "| tasks | wall [s] | user + sys [s] | peak memory (time -v) | plan's own: wall [s] | plan's own: peak memory | bytes per task |"
echo "|---|---|---|---|---|---|---|"
for k in $COUNTS; do
  printf '{"name": "seeds_%s", "bed": {"n_bed": 30}, "run": {"n_rods": 1, "t_end_T": 1},
 "grid": {"R": [7], "Lstar": [0.43], "seeds": {"count": %s}}}\n' "$k" "$k" > "$d/s.json"
  /usr/bin/time -v "$B/rodperc" plan "$d/s.json" --json --rate 30 --store "$d" \
    > "$d/p.json" 2> "$d/time.txt"
  /usr/bin/python3 - "$d/p.json" "$d/time.txt" "$k" <<'PY'
import json, re, sys
p = json.load(open(sys.argv[1]))
t = open(sys.argv[2]).read()
k = int(sys.argv[3])
def field(name):
    return re.search(re.escape(name) + r":\s*(\S+)", t).group(1)
wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")
wall_s = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
cpu = float(field("User time (seconds)")) + float(field("System time (seconds)"))
rss = int(field("Maximum resident set size (kbytes)")) * 1024
assert p["tasks"] == k, p["tasks"]
# A rodperc before plan reported itself (the baseline) has neither key: "-".
own_s = "%.2f" % p["plan_seconds"] if "plan_seconds" in p else "-"
own_m = "%.0f MB" % (p["plan_peak_memory_bytes"] / 1e6) if "plan_peak_memory_bytes" in p else "-"
print("| %d | %.2f | %.2f | %.0f MB | %s | %s | %.0f |" % (
    k, wall_s, cpu, rss / 1e6, own_s, own_m, rss / k))
PY
done
