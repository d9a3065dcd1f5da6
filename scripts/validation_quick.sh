#!/usr/bin/env bash
# Validation against the paper (docs/physics.md section 11), not part of CI: a few minutes on 2 cores.
# Runs R = 7 with L* = 0.43 (n = 5) and L* = 1 (n = 11), and spheres at R = 6 and R = 7, each on
# its own bed seed of the paper's protocol (3000 spheres), and prints what it measured beside
# the paper's values.
#   scripts/validation.sh --quick [RODS] [T_END]      (defaults 500 rods, 100 T)
set -euo pipefail
cd "$(dirname "$0")/.."
ROD=${1:-500}
TEND=${2:-100}
BIN=${RODPERC_BIN:-build/rodperc}
[ -x "$BIN" ] || { scripts/setup.sh; cmake -S . -B build >/dev/null; cmake --build build -j"$(nproc)" --target rodperc >/dev/null; }
out=${VALIDATE_DIR:-out/validate}
mkdir -p "$out"
run() {  # name, args...
  local name=$1; shift
  "$BIN" run "$@" --rods "$ROD" --t-end "$TEND" --quiet --out "$out/$name.h5"
}
run r7_L043 --R 7 --Lstar 0.43 --n 5 --seed 1 &
run r7_L1 --R 7 --Lstar 1 --n 11 --seed 2 &
wait
run sphere_r6 --R 6 --A 1 --n 1 --seed 3 &
run sphere_r7 --R 7 --A 1 --n 1 --seed 4 &
wait
for f in r7_L043 r7_L1 sphere_r6 sphere_r7; do "$BIN" summary "$out/$f.h5" --json > "$out/$f.json"; done
/usr/bin/python3 - "$out" "$ROD" "$TEND" <<'PY'
import json, sys, os
out, rods, tend = sys.argv[1], sys.argv[2], sys.argv[3]
def task(name):
    return json.load(open(os.path.join(out, name + ".json")))["tasks"][0]
def frac(t):
    return t["trapped"] / t["rods"]
def z5(t):
    z = t["Z_trapped"]; tot = sum(z.values())
    return (z.get("5", 0) / tot) if tot else float("nan")
def vp(t):
    return "n/a" if t["vp"] is None else "%.3f +- %.3f" % (t["vp"], t.get("vp_err") or 0)
a, b, s6, s7 = task("r7_L043"), task("r7_L1"), task("sphere_r6"), task("sphere_r7")
rows = [
    ("R=7 L*=0.43 n=5: trapped fraction", "%.3f" % frac(a), "0 (never trapped for L* <= 0.43)"),
    ("R=7 L*=0.43 n=5: v_p~", vp(a), "0.28"),
    ("R=7 L*=1 n=11: trapped fraction", "%.3f" % frac(b), "~1 above depth ~15 d_L"),
    ("R=7 L*=1 n=11: mean trap depth [d_L]", "%.2f" % (b["trap_depth_mean"] or float("nan")), "lambda = c/(L*-L*_c) ~ 2.3"),
    ("R=7 L*=1 n=11: share of trapped rods with Z=5", "%.2f" % z5(b), "Z = 5 for every trapped rod"),
    ("R=7 L*=1 n=11: v_p~", vp(b), "0.20"),
    ("sphere R=6 (< R_t = 6.464): trapped fraction", "%.3f" % frac(s6), "trapping (R < R_t)"),
    ("sphere R=6: v_p~", vp(s6), "0.25 to 0.36"),
    ("sphere R=7 (> R_t): trapped fraction", "%.3f" % frac(s7), "0 (passing)"),
    ("sphere R=7: v_p~", vp(s7), "0.25 to 0.36"),
    ("restitution e at R=7 (store)", "%.3f" % a["e"], "0.504"),
]
print("rodperc validation: %s rods per task, t_end %s T, beds of 3000 spheres (phi 0.60)" % (rods, tend))
w = max(len(r[0]) for r in rows)
print("%-*s  %-18s  %s" % (w, "quantity", "rodperc", "paper"))
for r in rows:
    print("%-*s  %-18s  %s" % (w, r[0], r[1], r[2]))
PY
