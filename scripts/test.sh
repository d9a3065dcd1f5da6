#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
cd build && ctest --output-on-failure -j"$(nproc)" "$@"
# The one-node Slurm test of jobs/ (installs slurm-wlm and munge, a few minutes): opt-in.
if [ "${RODPERC_SLURM_TESTS:-0}" = "1" ]; then
  cd .. && tests/slurm/run.sh build
fi
