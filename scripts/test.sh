#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
scripts/setup.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
cd build && ctest --output-on-failure -j"$(nproc)" "$@"
# The one-node Slurm test of jobs/ (installs slurm-wlm and munge, a few minutes): opt-in.
if [ "${RODPERC_SLURM_TESTS:-0}" = "1" ]; then
  cd .. && tests/slurm/run.sh build
fi
# The physics alone, without MPI, HDF5 or JSON (RODPERC_PHYSICS_ONLY, a few minutes): opt-in.
if [ "${RODPERC_PHYSICS_ONLY_TESTS:-0}" = "1" ]; then
  cd "$ROOT"
  cmake -S . -B build-physics -DCMAKE_BUILD_TYPE=Release -DRODPERC_PHYSICS_ONLY=ON >/dev/null
  cmake --build build-physics -j"$(nproc)"
  cd build-physics && ctest --output-on-failure -j"$(nproc)"
fi
