#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the demo campaign (sweeps/demo.json) on
# the local cores with mpirun, indexes the store and draws every figure it supports.
#   scripts/demo.sh [SWEEP] [OUTDIR]     (defaults sweeps/demo.json, out/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
SWEEP=${1:-sweeps/demo.json}
OUT=${2:-out/demo}
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target rodperc
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
mkdir -p "$OUT"
build/rodperc plan "$SWEEP"
# One master (it sleeps while it waits) and one worker per core.
ranks=$(( $(nproc) + 1 ))
mpirun --oversubscribe -n "$ranks" build/rodperc sweep "$SWEEP" --store "$OUT/campaign.h5" --progress-interval 30
build/rodperc status "$OUT/campaign.h5"
if build/rodperc --help | grep -q '^  index'; then
  build/rodperc index "$OUT/campaign.h5" --csv "$OUT/index"
fi
if [ -f analysis/figures.py ]; then
  /usr/bin/python3 analysis/figures.py "$OUT/campaign.h5" --out "$OUT/figures"
  echo "figures in $OUT/figures"
fi
