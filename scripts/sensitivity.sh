#!/usr/bin/env bash
# The v_p sensitivity study of docs/VALIDATION.md (not part of CI, about 10 minutes on 2 cores):
# rods at R = 7, L* = 0.43, n = 5 and spheres at R = 6 and 7 under the mass/inertia model, the
# time step, the clipped force, the drop height (sweeps/sensitivity/default_bed.json) and three
# bed-protocol variants (sweeps/sensitivity/bed_*.json), plus the fit window of the index
# (re-indexed with other --vp-* options). Stores and CSV tables in out/sensitivity.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${RODPERC_BIN:-build/rodperc}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
OUT=out/sensitivity
mkdir -p "$OUT"
ranks=$(( $(nproc) + 1 ))
for sw in sweeps/sensitivity/*.json; do
  name=$(basename "$sw" .json)
  store="$OUT/$name.h5"
  if [ -e "$store" ]; then
    mpirun --oversubscribe -n "$ranks" "$BIN" sweep --resume "$store" --progress-interval 120 >/dev/null
  else
    mpirun --oversubscribe -n "$ranks" "$BIN" sweep "$sw" --store "$store" --progress-interval 120 >/dev/null
  fi
  "$BIN" index "$store" --csv "$OUT/$name" --quiet --force
done
# The fit window: a longer entry transient and a larger minimum share of rods per bin.
"$BIN" index "$OUT/default_bed.h5" --csv "$OUT/default_bed_skip5" --vp-skip-entry 5 --quiet --force
"$BIN" index "$OUT/default_bed.h5" --csv "$OUT/default_bed_frac30" --vp-min-rod-fraction 0.3 --quiet --force
"$BIN" index "$OUT/default_bed.h5" --csv "$OUT/default_bed" --quiet --force  # the default index back in the store
echo "sensitivity: stores and tables in $OUT (${SECONDS} s)"
