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
# The derived results into the store's /index (and as CSV), then every figure the store supports.
build/rodperc index "$OUT/campaign.h5" --csv "$OUT/index" --force
# The pore network of each bed (/beds/<id>/pores, docs/PORES.md) for the pore figures.
build/rodperc pores "$OUT/campaign.h5" --write >/dev/null
/usr/bin/python3 analysis/figures.py "$OUT/campaign.h5" --out "$OUT/figures" --rodperc build/rodperc
echo "demo: index tables in $OUT/index, figures in $OUT/figures (list: $OUT/figures/figures.txt), ${SECONDS} s in all"
