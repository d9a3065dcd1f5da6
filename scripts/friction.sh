#!/usr/bin/env bash
# The first friction study (not part of CI): runs sweeps/friction.json (40 tasks of 1000 rods,
# 100 T, R = 7, mu = 0, 0.1, 0.3, 0.5; about 0.7 core-hours, most frictional rods arrest early),
# indexes it (one row per mu), draws the friction figures (figF1-4) and the paper's Fig. 2 at
# each mu, and writes docs/FRICTION.md with its figures in
# docs/figures/friction. The store goes to out/friction (a finished store is reused: the sweep
# resumes, so rerunning only redraws the report).
#   scripts/friction.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/study_env.sh
run_study out/friction sweeps/friction.json
FIG=docs/figures/friction
mkdir -p "$FIG"
/usr/bin/python3 analysis/figures.py "$store" --out "$OUT/figures" --rodperc "$BIN" \
  --only figF1_friction_regime,figF2_friction_lambda,figF3_friction_vp,figF4_friction_orientation >/dev/null
cp "$OUT"/figures/figF*.png "$FIG"/
# The paper's Fig. 2 (trapped fraction with depth, lambda(L*) and its divergence fit) at each
# mu: the index never pools two mu, so each is drawn from its own rows.
for mu in 0 0.1 0.3 0.5; do
  /usr/bin/python3 analysis/figures.py "$store" --out "$OUT/figures_mu$mu" --mu "$mu" --rodperc "$BIN" \
    --only fig02_trapped_fraction >/dev/null
  cp "$OUT/figures_mu$mu/fig02_trapped_fraction.png" "$FIG/fig02_trapped_fraction_mu$mu.png"
done
/usr/bin/python3 analysis/friction_report.py --study "$OUT" --figures "$FIG" --out docs/FRICTION.md
echo "friction: docs/FRICTION.md and $FIG written (${SECONDS} s)"
