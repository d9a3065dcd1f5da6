#!/usr/bin/env bash
# Validation at the paper's statistics (not part of CI): runs sweeps/validation.json (155 tasks
# of 500 rods on five beds, 100 T; at most 0.65 core-hours, about 1.5 hours on 2 loaded cores),
# the v_p sensitivity study (scripts/sensitivity.sh, about 10 minutes) and the trapping one
# (scripts/sensitivity_trapping.sh, at most 0.5 core-hours), indexes them, and writes docs/VALIDATION.md with
# its figures in docs/figures/validation. Stores go to out/validation (a finished store is
# reused: the sweep resumes, so rerunning only redraws the report).
#   scripts/validation.sh [--skip-sensitivity]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/study_env.sh
run_study out/validation sweeps/validation.json
[ "${1:-}" = "--skip-sensitivity" ] || { scripts/sensitivity.sh; scripts/sensitivity_trapping.sh; }
mkdir -p docs/figures/validation
/usr/bin/python3 analysis/figures.py "$store" --out "$OUT/figures" --rodperc "$BIN" >/dev/null
for f in fig02_trapped_fraction fig03_phase_diagram fig04_trapped_orientation fig06_stopping fig07_zbar \
         fig08_vp_vs_n fig09_vp_vs_A fig10_vp_vs_Lstar figS1_trapped_Z; do
  [ -e "$OUT/figures/$f.png" ] && cp "$OUT/figures/$f.png" docs/figures/validation/
done
/usr/bin/python3 analysis/validation_report.py --validation "$OUT" --sensitivity out/sensitivity \
  --trapping-sensitivity out/sensitivity_trapping --rodperc "$BIN" \
  --figures docs/figures/validation --out docs/VALIDATION.md
echo "validation: docs/VALIDATION.md and docs/figures/validation written (${SECONDS} s)"
