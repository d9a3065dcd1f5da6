#!/usr/bin/env bash
# Validation against the paper (not part of CI), the one script for it:
#   scripts/validation.sh --quick [RODS] [T_END]   four single tasks beside the paper's values,
#                                                  printed (minutes; scripts/validation_quick.sh)
#   scripts/validation.sh [--skip-sensitivity] [--update-docs]
# The full run: sweeps/validation.json (155 tasks of 500 rods on five beds, 100 T; at most 0.65
# core-hours, about 1.5 hours on 2 loaded cores), the v_p sensitivity study
# (scripts/sensitivity.sh, about 10 minutes) and the trapping one (scripts/sensitivity_trapping.sh,
# at most 0.5 core-hours), indexed, and the report out/validation/VALIDATION.md with its figures;
# only --update-docs writes the tracked docs/VALIDATION.md and docs/figures/validation instead.
# Stores go to out/validation (a finished store is reused: the sweep resumes, so rerunning only
# redraws the report).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--quick" ]; then shift; exec scripts/validation_quick.sh "$@"; fi
sens=1 docs=0
for a in "$@"; do
  case $a in
    --skip-sensitivity) sens=0 ;;
    --update-docs) docs=1 ;;
    *) echo "validation.sh: unknown option $a (--quick, --skip-sensitivity, --update-docs)" >&2; exit 2 ;;
  esac
done
source scripts/study_env.sh
run_study out/validation sweeps/validation.json
[ "$sens" = 0 ] || { scripts/sensitivity.sh; scripts/sensitivity_trapping.sh; }
report=out/validation/VALIDATION.md figdir=out/validation/report_figures
if [ "$docs" = 1 ]; then report=docs/VALIDATION.md figdir=docs/figures/validation; fi
mkdir -p "$figdir"
/usr/bin/python3 analysis/figures.py "$store" --out "$OUT/figures" --rodperc "$BIN" >/dev/null
for f in fig02_trapped_fraction fig03_phase_diagram fig04_trapped_orientation fig06_stopping fig07_zbar \
         fig08_vp_vs_n fig09_vp_vs_A fig10_vp_vs_Lstar figS1_trapped_Z; do
  [ -e "$OUT/figures/$f.png" ] && cp "$OUT/figures/$f.png" "$figdir/"
done
/usr/bin/python3 analysis/validation_report.py --validation "$OUT" --sensitivity out/sensitivity \
  --trapping-sensitivity out/sensitivity_trapping --rodperc "$BIN" \
  --figures "$figdir" --out "$report"
echo "validation: $report and $figdir written (${SECONDS} s)"
