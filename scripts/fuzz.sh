#!/usr/bin/env bash
# Fuzzes the text readers with libFuzzer (tests/fuzz: sweep files, manifests, text beds), built
# with clang++-14 and ASan + UBSan as a project of its own (tests/fuzz/CMakeLists.txt).
#
#   scripts/fuzz.sh [SECONDS]               every target for SECONDS (default 25) each
#   scripts/fuzz.sh --target NAME [SECONDS] one target (sweep_reader, manifest_reader,
#                                           bed_text_reader): the CTest tests fuzz_NAME
#   scripts/fuzz.sh --build                 only build (the CTest fixture fuzz_build)
#   scripts/fuzz.sh --long SECONDS [NAME...] [-- LIBFUZZER_FLAGS...]
#                                           a developer's longer run: the inputs it finds are
#                                           kept in BUILD/corpus/NAME and grow from run to run
#
# The checked-in seeds (tests/fuzz/corpus/NAME) are only read: they are copied into a temporary
# directory (BUILD/corpus/NAME with --long), where libFuzzer adds what it finds. The inputs of
# past findings there (crash-*, slow-*) first run once each. Crashes, sanitizer reports, other
# exceptions than InputError, timeouts (> 10 s for one input) and memory over 2 GB are findings:
# the input is saved as BUILD/artifacts/NAME/crash-* (or timeout-*, oom-*, leak-*) and the exit
# status is 1. Exit 2: clang or libFuzzer is missing, or the build failed.
# BUILD is $RODPERC_FUZZ_BUILD, else build-fuzz in the checkout.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${RODPERC_FUZZ_BUILD:-$ROOT/build-fuzz}
TARGETS=(sweep_reader manifest_reader bed_text_reader)

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

mode=all secs=25 names=() extra=()
case "${1:-}" in
  --build) mode=build ;;
  --target) mode=target; [ $# -ge 2 ] || usage; names=("$2"); secs=${3:-25} ;;
  --long)
    mode=long; [ $# -ge 2 ] || usage; secs=$2; shift 2
    while [ $# -gt 0 ]; do
      if [ "$1" = "--" ]; then shift; extra=("$@"); break; fi
      names+=("$1"); shift
    done ;;
  -h|--help) usage ;;
  "") ;;
  *) secs=$1 ;;
esac
[[ "$secs" =~ ^[0-9]+$ ]] || usage
((${#names[@]})) || names=("${TARGETS[@]}")
for n in "${names[@]}"; do
  [[ " ${TARGETS[*]} " == *" $n "* ]] || { echo "fuzz: no target '$n' (${TARGETS[*]})" >&2; exit 2; }
done

# scripts/setup.sh installs both: their absence is a broken machine, not a reason to skip.
CXX_FUZZ=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$CXX_FUZZ" ]; then
  echo "fuzz: clang++ not found (Debian clang-14; scripts/setup.sh installs it)" >&2
  exit 2
fi
runtime=$("$CXX_FUZZ" -print-runtime-dir 2>/dev/null || true)
if [ ! -f "$runtime/libclang_rt.fuzzer-x86_64.a" ]; then
  echo "fuzz: libFuzzer's runtime is not in '$runtime' (Debian libclang-rt-14-dev and" \
       "libfuzzer-14-dev; scripts/setup.sh installs them)" >&2
  exit 2
fi

# One build at a time: the CTest tests may start this script side by side.
mkdir -p "$BUILD"
(
  flock 9
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    CXX=$CXX_FUZZ cmake -S tests/fuzz -B "$BUILD" >/dev/null
  fi
  cmake --build "$BUILD" -j"$(nproc)" >"$BUILD/build.log" 2>&1 || {
    tail -n 60 "$BUILD/build.log" >&2
    echo "fuzz: the build failed ($BUILD/build.log)" >&2
    exit 2
  }
) 9>"$BUILD/.lock"
[ "$mode" = build ] && { echo "fuzz: built ${TARGETS[*]} in $BUILD"; exit 0; }

work_root=$(mktemp -d)
trap 'rm -rf "$work_root"' EXIT
# Show what libFuzzer said about a finding, and how to run the input again.
report() {  # name log exit-status input
  {
    grep -E "^(==[0-9]+== ?ERROR|SUMMARY|fuzz finding|.*runtime error|.*Assertion)" "$2" || true
    grep -E "^ +#[0-9]+ " "$2" | grep -vE "fuzzer::|__sanitizer|libc\.so|_start|/nptl/|/stdlib/" |
      head -n 12 || true
  } | awk '!seen[$0]++' | cut -c1-300 >&2
  echo "fuzz: $1: FINDING (libFuzzer exit $3); reproduce: $BUILD/fuzz_$1 $4" >&2
}
failed=()
for n in "${names[@]}"; do
  seeds=$ROOT/tests/fuzz/corpus/$n
  art=$BUILD/artifacts/$n
  mkdir -p "$art"
  if [ "$mode" = long ]; then
    corpus=$BUILD/corpus/$n
  else
    corpus=$work_root/$n
  fi
  mkdir -p "$corpus"
  # The inputs of past findings (crash-*, slow-*) run once each, whole; the others seed the
  # fuzzing, in a copy: libFuzzer writes what it finds into its first corpus directory.
  regress=() nseeds=0
  for f in "$seeds"/*; do
    case "${f##*/}" in
      crash-* | slow-*) regress+=("$f") ;;
      *) cp -n "$f" "$corpus/"; nseeds=$((nseeds + 1)) ;;
    esac
  done
  log=$BUILD/$n.log
  # One process each, so that every past finding still there is reported, not only the first.
  for f in "${regress[@]}"; do
    rc=0
    "$BUILD/fuzz_$n" -rss_limit_mb=2048 -timeout=10 "$f" >"$log.regress" 2>&1 || rc=$?
    if [ "$rc" -ne 0 ]; then
      [[ " ${failed[*]} " == *" $n "* ]] || failed+=("$n")
      report "$n" "$log.regress" "$rc" "$f"
      cp "$log.regress" "$art/${f##*/}.log"
    else
      echo "fuzz: $n: ${f##*/} (a past finding) passes"
    fi
  done
  echo "fuzz: $n for ${secs} s from $nseeds seeds (log $log)"
  # max_len: the seeds are at most a few kB; without it libFuzzer would take the largest file.
  rc=0
  "$BUILD/fuzz_$n" -max_total_time="$secs" -max_len=16384 -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$art/" "${extra[@]}" "$corpus" >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    [[ " ${failed[*]} " == *" $n "* ]] || failed+=("$n")
    newest=$(ls -t "$art" | head -n 1)
    report "$n" "$log" "$rc" "$art/${newest:-<input>}"
  else
    echo "fuzz: $n: no finding in ${runs:-?} runs (${rate:-?} exec/s)"
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
