#!/usr/bin/env bash
# rodperc against LAMMPS with friction (docs/physics.md 3.1, 4.1), one core.
#
#   bench/peers/lammps/friction.sh [--mu "0.5 0.3"] [--build DIR] [run.sh options ...]
#
# 1. friction_check.py: one rod in two grooves (the geometry of rodperc's unit test
#    RodInGroovesSticksAboveTheComputedThresholdAndSlidesBelow) in LAMMPS with the harness's
#    pair gran/hooke/history + fix rigid/small input and in rodperc (bench_peer_groove): the
#    rod must stick at 1.1 mu_c, slide at 0.9 mu_c, slide further at mu = 0, and the two codes'
#    slides agree to 1e-4 d_L. Stops here (exit 1) when LAMMPS does not apply friction.
# 2. run.sh --mu MU for each MU (default 0.5): the two cases (R = 7, L* = 0.43, n = 5 and L* = 1,
#    n = 11), equilibrated 2 T by rodperc without friction (the frictionless case's state),
#    then both codes with friction from that state for 1 T (the contact history starts empty in
#    both at the window start); compare.py's table (mean v_z, stalled fraction, depth gained,
#    ns/rod-step of both). Work dirs <build>/peer-lammps-mu<MU>.
# Other options go to run.sh (--repeats, --rods, --samples, --clock, ...; not --mu, --work).
# Exit status 1 when the check fails or the physics of a run disagree. Not part of CI.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
MUS="0.5"
BUILD="$ROOT/build-peer"
PASS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --mu) MUS=$2; shift 2 ;;
    --build) BUILD=$2; PASS+=(--build "$2"); shift 2 ;;
    --work) echo "friction.sh: --work is per mu (<build>/peer-lammps-mu<MU>)" >&2; exit 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) PASS+=("$1"); shift ;;
  esac
done
log() { echo "[peer-lammps friction $(date +%H:%M:%S)] $*" >&2; }

log "building bench_peer_groove in $BUILD (Release)"
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release > "$BUILD.cmake.log" 2>&1 || { cat "$BUILD.cmake.log" >&2; exit 1; }
cmake --build "$BUILD" --target bench_peer_groove -j 2 > "$BUILD.build.log" 2>&1 || { tail -40 "$BUILD.build.log" >&2; exit 1; }
SUDO=$([ "$(id -u)" -eq 0 ] || echo sudo)
command -v lmp > /dev/null 2>&1 || { log "lmp missing: installing Debian's lammps (apt)"; $SUDO apt-get update -q > /dev/null &&
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q lammps > /dev/null; }
log "one rod in two grooves: does LAMMPS apply friction, as rodperc does?"
OMP_NUM_THREADS=1 /usr/bin/python3 "$HERE/friction_check.py" "$BUILD/peer-lammps-friction-check" \
  --rodperc "$BUILD/bench/bench_peer_groove"

rc=0
for mu in $MUS; do
  log "mu = $mu: run.sh --mu $mu ${PASS[*]}"
  echo "== mu = $mu"
  "$HERE/run.sh" --mu "$mu" "${PASS[@]}" || rc=1
done
exit $rc
