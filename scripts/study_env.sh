# Sourced by the study scripts (validation.sh, friction.sh) after `set -euo pipefail` and `cd` to
# the repository: $BIN (RODPERC_BIN, else build/rodperc, built when missing), Open MPI as root,
# $ranks (one worker per core), and run_sweep SWEEP STORE: a new store, the resume of an
# unfinished one, or nothing for a complete one (a resume would refuse a store of another
# rodperc version, and a complete store needs none).
BIN=${RODPERC_BIN:-build/rodperc}
if [ ! -x "$BIN" ]; then
  scripts/setup.sh
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)" --target rodperc
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
ranks=$(( $(nproc) + 1 ))
run_sweep() {
  local sweep=$1 store=$2
  if [ -e "$store" ] && "$BIN" status "$store" | head -1 | grep -q ' 0 pending, 0 failed, 0 corrupt'; then
    echo "$(basename "$0"): $store is complete; drawing the report from it"
  elif [ -e "$store" ]; then
    # RODPERC_ALLOW_VERSION_CHANGE=1: resume a store a previous rodperc version started (only
    # when the physics is known to be the same; the store records both versions).
    mpirun --oversubscribe -n "$ranks" "$BIN" sweep --resume "$store" --progress-interval 60 \
      ${RODPERC_ALLOW_VERSION_CHANGE:+--allow-version-change}
  else
    mpirun --oversubscribe -n "$ranks" "$BIN" sweep "$sweep" --store "$store" --progress-interval 60
  fi
}
# run_study DIR SWEEP: the store DIR/campaign.h5 of SWEEP swept (run_sweep) and indexed, with
# the index tables as CSV in DIR/index; sets $OUT = DIR and $store.
run_study() {
  OUT=$1
  store="$OUT/campaign.h5"
  mkdir -p "$OUT"
  run_sweep "$2" "$store"
  "$BIN" index "$store" --csv "$OUT/index" --quiet --force
}
