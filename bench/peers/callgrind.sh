#!/usr/bin/env bash
# Instructions per rod-step of rodperc: a cost metric that does not drift with the load of a
# shared machine (timings do). A short fixed run, counted by valgrind --tool=callgrind with
# collection toggled on inside run_task only (bed load and file I/O excluded):
#
#   bench/peers/callgrind.sh [--rods N] [--steps S] [--build DIR] [--jobs J]
#                            [--dem-path simd|scalar]
#
# Defaults: 1000 rods, 2012 steps (0.1 T), build dir <repo>/build-peer. For (R = 7, L* = 0.43,
# n = 5) and (R = 7, L* = 1, n = 11): the rods of bench/peers/lammps (placed inside the default
# bed at rest, as bench_dem, then 2 T = 40240 steps of rodperc percolation, natively), then the
# counted run of S steps from that state. The state depends on the physics, so the count is
# comparable between commits that keep the results bit-identical; say so when it changes.
# Prints one line per case and last
#   instructions per rod-step: n=5 X, n=11 Y
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
RODS=1000
STEPS=2012
BUILD="$ROOT/build-peer"
JOBS=2
DEM_PATH=simd
while [ $# -gt 0 ]; do
  case "$1" in
    --rods) RODS=$2; shift 2 ;;
    --steps) STEPS=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --dem-path) DEM_PATH=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "callgrind.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
command -v valgrind > /dev/null || { echo "callgrind.sh: valgrind missing (apt-get install valgrind)" >&2; exit 1; }
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release > "$BUILD.cmake.log" 2>&1 || { cat "$BUILD.cmake.log" >&2; exit 1; }
cmake --build "$BUILD" --target bench_peer_lammps -j "$JOBS" > "$BUILD.build.log" 2>&1 || { tail -40 "$BUILD.build.log" >&2; exit 1; }
DRV="$BUILD/bench/bench_peer_lammps"
# The bed cache is keyed by bed_protocol_id; drop entries older than the driver too, so that a
# rebuilt bed algorithm whose id was not bumped is never read stale.
[ -d "$BUILD/peer-beds" ] && find "$BUILD/peer-beds" -name 'bed-*.bin' ! -newer "$DRV" -delete
WORK="$BUILD/peer-callgrind"
mkdir -p "$WORK"

declare -A LSTAR=([n5]=0.43 [n11]=1) NCON=([n5]=5 [n11]=11) RESULT=()
for c in n5 n11; do
  d="$WORK/$c"
  rm -rf "$d"
  "$DRV" prepare --R 7 --Lstar "${LSTAR[$c]}" --n "${NCON[$c]}" --rods "$RODS" --equil-steps 40240 \
    --bed-cache "$BUILD/peer-beds" --out "$d" > /dev/null
  S=$(awk '$1 == "sample_steps" {print $3}' "$d/info.txt")
  valgrind --tool=callgrind --toggle-collect='*run_task*' --callgrind-out-file="$d/callgrind.out" \
    "$DRV" run --state "$d/state.bin" --steps "$STEPS" --sample "$S" --rods "$RODS" --dem-path "$DEM_PATH" > "$d/run.out" 2> "$d/valgrind.log"
  ir=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$d/valgrind.log" | tail -1)
  rs=$(sed -n 's/.* rod_steps \([0-9]*\).*/\1/p' "$d/run.out")
  [ -n "$ir" ] && [ -n "$rs" ] || { cat "$d/valgrind.log" >&2; exit 1; }
  RESULT[$c]=$(awk -v a="$ir" -v b="$rs" 'BEGIN {printf "%.1f", a / b}')
  echo "R = 7, L* = ${LSTAR[$c]}, n = ${NCON[$c]}: $ir instructions in run_task for $rs rod-steps: ${RESULT[$c]} per rod-step"
done
echo "dem path $DEM_PATH ($(sed -n 's/.* dem_lanes \([0-9]*\).*/\1/p' "$WORK/n5/run.out") lanes under valgrind)"
echo "instructions per rod-step: n=5 ${RESULT[n5]}, n=11 ${RESULT[n11]}"
