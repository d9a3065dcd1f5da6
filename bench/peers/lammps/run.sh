#!/usr/bin/env bash
# rodperc against LAMMPS on the same rods, the same bed and the same percolating state, one core.
#
#   bench/peers/lammps/run.sh [--rods N] [--samples M] [--repeats K] [--equil-steps E]
#                             [--build DIR] [--work DIR] [--jobs J] [--clock cpu|wall] [--mu MU]
#                             [--contact hooke|hertz] [--dem-path simd|scalar]
#
# Defaults: 1000 rods, M = 20 samples of 1006 steps (20120 steps = 1.0 T), K = 3 repeats,
# E = 40240 equilibration steps (2 T), build dir <repo>/build-peer, work dir <build>/peer-lammps.
# --clock: the ratio on the last line is of CPU times (default; LAMMPS: Loop time x its "% CPU
# use") or of wall times (LAMMPS: Loop time). Both are printed; on a shared machine the wall
# time also counts the time slices other processes take.
# --mu MU > 0: friction in both codes over the window, from the same frictionless equilibration
# (bench/peers/lammps/friction.sh); work dir <build>/peer-lammps-mu<MU> by default.
# --contact hertz: the Hertz law in both codes (docs/physics.md 3.2; LAMMPS pair
# gran/hertz/history), the equilibration included; work dir <build>/peer-lammps-hertz[-mu<MU>].
# --dem-path: run_task's path (default simd, several rods per vector register; scalar: rod
# after rod), bitwise the same results.
# Not part of CI. Installs Debian's lammps with apt when `lmp` is missing, builds
# bench_peer_lammps (cmake Release), then for (R = 7, L* = 0.43, n = 5) and (R = 7, L* = 1,
# n = 11):
#   1. bench_peer_lammps prepare: the default bed make_bed_for_seed(1, 3000, Material{}), N rods
#      placed inside it at rest without overlaps (as bench_dem), 2 T of rodperc percolation to
#      reach a percolating state; writes that state and the equivalent LAMMPS data file, fix
#      rigid/small infile and input (bench/bench_peer_lammps.cpp says what each holds);
#   2. K repeats, alternating the two codes (order flipped every repeat): `lmp` serial
#      (cost: its Loop time and "% CPU use") and bench_peer_lammps run (cost: wall and CPU time
#      of run_task, medians of 3 back-to-back runs, since one takes under a second), the same
#      number of steps from the same state;
#   3. compare.py: medians, ratios, physics (mean v_z over the window, stalled fraction, depth
#      gained, each with its error). The last line printed is
#        speedup vs lammps per rod-step: n=5 X.X, n=11 Y.Y
# Exit status 1 when the physics disagree.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
RODS=1000
SAMPLES=20
REPEATS=3
EQUIL=40240
BUILD="$ROOT/build-peer"
WORK=""
JOBS=2
DEM_PATH=simd
CLOCK=cpu
MU=0
CONTACT=hooke
while [ $# -gt 0 ]; do
  case "$1" in
    --rods) RODS=$2; shift 2 ;;
    --samples) SAMPLES=$2; shift 2 ;;
    --repeats) REPEATS=$2; shift 2 ;;
    --equil-steps) EQUIL=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --dem-path) DEM_PATH=$2; shift 2 ;;
    --clock) CLOCK=$2; shift 2 ;;
    --mu) MU=$2; shift 2 ;;
    --contact) CONTACT=$2; shift 2 ;;
    -h|--help) sed -n '2,34p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
case "$CONTACT" in hooke|hertz) ;; *) echo "run.sh: --contact must be hooke or hertz" >&2; exit 2 ;; esac
WORK=${WORK:-$BUILD/peer-lammps$([ "$CONTACT" = hooke ] || echo "-$CONTACT")$([ "$MU" = 0 ] || echo "-mu$MU")}
export OMP_NUM_THREADS=1
log() { echo "[peer-lammps $(date +%H:%M:%S)] $*" >&2; }

if ! command -v lmp > /dev/null 2>&1; then
  log "lmp missing: installing Debian's lammps"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -q > /dev/null
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q lammps > /dev/null
fi
log "$(lmp -h 2>/dev/null | grep -m1 -E '^Large-scale|LAMMPS' || echo lmp) ($(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?'))"

log "building bench_peer_lammps in $BUILD (Release)"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release > "$BUILD.cmake.log" 2>&1 || { cat "$BUILD.cmake.log" >&2; exit 1; }
cmake --build "$BUILD" --target bench_peer_lammps -j "$JOBS" > "$BUILD.build.log" 2>&1 || { tail -40 "$BUILD.build.log" >&2; exit 1; }
DRV="$BUILD/bench/bench_peer_lammps"
# The bed cache is keyed by bed_protocol_id; drop entries older than the driver too, so that a
# rebuilt bed algorithm whose id was not bumped is never read stale.
[ -d "$BUILD/peer-beds" ] && find "$BUILD/peer-beds" -name 'bed-*.bin' ! -newer "$DRV" -delete

mkdir -p "$WORK"
declare -A LSTAR=([n5]=0.43 [n11]=1) NCON=([n5]=5 [n11]=11)
for c in n5 n11; do
  rm -rf "${WORK:?}/$c"
  log "prepare $c (R = 7, L* = ${LSTAR[$c]}, n = ${NCON[$c]}, $RODS rods)"
  "$DRV" prepare --R 7 --Lstar "${LSTAR[$c]}" --n "${NCON[$c]}" --rods "$RODS" --equil-steps "$EQUIL" \
    --bed-cache "$BUILD/peer-beds" --mu "$MU" --contact "$CONTACT" --out "$WORK/$c" >&2
done

for rep in $(seq 1 "$REPEATS"); do
  for c in n5 n11; do
    d="$WORK/$c"
    S=$(awk '$1 == "sample_steps" {print $3}' "$d/info.txt")
    N=$((S * SAMPLES))
    run_lmp() {
      (cd "$d" && lmp -in in.lmp -log "lmp_$rep.log" -screen none -var steps "$N" -var sample "$S" \
        -var dumpfile "$([ "$rep" -eq 1 ] && echo lmp_dump_1.txt || echo /dev/null)")
      log "$c repeat $rep: LAMMPS $(grep -m1 'Loop time' "$d/lmp_$rep.log")"
    }
    run_rp() {
      local traj=()
      [ "$rep" -eq 1 ] && traj=(--traj "$d/rp")
      "$DRV" run --state "$d/state.bin" --steps "$N" --sample "$S" --repeat 3 --mu "$MU" --contact "$CONTACT" --dem-path "$DEM_PATH" "${traj[@]}" > "$d/rp_$rep.out"
      log "$c repeat $rep: rodperc $(cat "$d/rp_$rep.out")"
    }
    if [ $((rep % 2)) -eq 1 ]; then run_lmp; run_rp; else run_rp; run_lmp; fi
  done
done

echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc --all) cores; LAMMPS $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?'); rodperc $(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo nogit), dem path $DEM_PATH, contact $CONTACT, mu $MU"
/usr/bin/python3 "$HERE/compare.py" "$WORK" --clock "$CLOCK"
