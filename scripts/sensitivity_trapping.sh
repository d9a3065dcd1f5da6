#!/usr/bin/env bash
# The trapping sensitivity study of docs/VALIDATION.md (not part of CI; about 0.5 core-hours,
# an upper bound, for 30 tasks of 500 rods and two of 5000): lambda(L*), L*_c and c at R = 7 on
# bed 1 under each variant of sweeps/sensitivity_trapping/ (run length, mass and inertia model,
# drop height (0.6 and 5 d_L), trap threshold, time step, 5000 rods, a bed variant), each indexed, then the
# table of analysis/trapping_sensitivity_report.py. Stores and CSV tables in
# out/sensitivity_trapping; a finished store is reused, an unfinished one resumed (with the
# binary that started it: a resume refuses a store of another rodperc version).
#   scripts/sensitivity_trapping.sh [--table-only | VARIANT ...]   (VARIANT: a file name of
#   sweeps/sensitivity_trapping/ without .json, in the order to run; default all)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/study_env.sh
OUT_ALL=out/sensitivity_trapping
mkdir -p "$OUT_ALL"
if [ "${1:-}" != "--table-only" ]; then
  names=("$@")
  if [ ${#names[@]} -eq 0 ]; then
    for sw in sweeps/sensitivity_trapping/*.json; do names+=("$(basename "$sw" .json)"); done
  fi
  for name in "${names[@]}"; do
    sw=sweeps/sensitivity_trapping/$name.json
    [ -e "$sw" ] || { echo "sensitivity_trapping: no variant $name ($sw)" >&2; exit 2; }
    # One variant that fails (its tasks recorded as failed, exit 4) does not stop the others.
    run_study "$OUT_ALL/$name" "$sw" || echo "sensitivity_trapping: $name did not finish (rodperc status $OUT_ALL/$name/campaign.h5)" >&2
  done
fi
/usr/bin/python3 analysis/trapping_sensitivity_report.py "$OUT_ALL" > "$OUT_ALL/table.md"
echo "sensitivity_trapping: stores, tables and $OUT_ALL/table.md (${SECONDS} s)"
