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
# The checked-in seeds (tests/fuzz/corpus/NAME) are only read: new inputs go to a temporary
# directory (or BUILD/corpus with --long), listed first so that libFuzzer writes there. Crashes,
# sanitizer reports, other exceptions than InputError, timeouts (> 10 s for one input) and
# memory over 2 GB are findings: the input is saved as BUILD/artifacts/NAME/crash-* (or
# timeout-*, oom-*, leak-*) and the exit status is 1. Exit 2: clang or libFuzzer is missing.
# BUILD is $RODPERC_FUZZ_BUILD, else build-fuzz in the checkout.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${RODPERC_FUZZ_BUILD:-$ROOT/build-fuzz}
TARGETS=(sweep_reader manifest_reader bed_text_reader)

usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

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
  log=$BUILD/$n.log
  echo "fuzz: $n for ${secs} s over $(ls "$seeds" | wc -l) seeds (log $log)"
  rc=0
  "$BUILD/fuzz_$n" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$art/" "${extra[@]}" "$corpus" "$seeds" \
    >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    failed+=("$n")
    grep -E "^(==[0-9]+==ERROR|SUMMARY|fuzz finding|.*runtime error)" "$log" | head -n 20 >&2 || true
    tail -n 40 "$log" >&2
    newest=$(ls -t "$art" | head -n 1)
    echo "fuzz: $n: FINDING (libFuzzer exit $rc) after ${runs:-?} runs;" \
         "reproduce: $BUILD/fuzz_$n $art/${newest:-<input>}" >&2
  else
    echo "fuzz: $n: no finding in ${runs:-?} runs (${rate:-?} exec/s)"
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
