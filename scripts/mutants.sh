#!/usr/bin/env bash
# Mutation harness (not part of CI): does the suite fail when the code is wrong?
#
# Every scripts/mutants/*.patch is one small plausible bug. Its first line names the tests
# that must catch it:
#   # tests: test_store_checksums test_sweep_bounds:SweepBounds.* py_test_promises mpi_np2
# (a GoogleTest executable, optionally with a --gtest_filter after ':'; a Python test
# tests/py/NAME.py as py_NAME, optionally with a unittest -k pattern after ':'; anything else
# is a ctest name). The second line says what the bug is. Each patch is applied alone to a
# scratch worktree of HEAD, the targets those tests need are rebuilt incrementally, the tests
# run with stop-on-first-failure, and the patch is reverted. A mutant is killed when a test fails (or times out), survives when all pass.
# Before any mutant the same tests run on the unmutated tree and must pass: a kill then means
# the bug, not a broken suite.
#
#   scripts/mutants.sh [--build-dir DIR] [--jobs N] [--timeout S] [NAME ...]
#
# A new mutant: make the change in a clean checkout, `git diff > scripts/mutants/NAME.patch`,
# revert it, and put the two header lines above the diff (git apply skips them).
#
# DIR (default ${TMPDIR:-/tmp}/rodperc-mutants) keeps the scratch worktree (DIR/src) and its
# build (DIR/build) between runs, so only the first run builds everything. NAME selects
# patches by file name (without .patch). Prints one line per mutant, then the score and the
# survivors; exit 0 only when every mutant is killed. The scratch copy is HEAD: commit first.
set -euo pipefail

# Bash reads a script while it runs it: run from a copy, so that editing this file during a
# long run cannot change the run.
if [ -z "${RODPERC_MUTANTS_COPY:-}" ]; then
  RODPERC_MUTANTS_REPO=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
  RODPERC_MUTANTS_COPY=$(mktemp "${TMPDIR:-/tmp}/mutants.XXXXXX")
  export RODPERC_MUTANTS_REPO RODPERC_MUTANTS_COPY
  cp "$0" "$RODPERC_MUTANTS_COPY"
  exec bash "$RODPERC_MUTANTS_COPY" "$@"
fi
trap 'rm -f "$RODPERC_MUTANTS_COPY"' EXIT
repo=$RODPERC_MUTANTS_REPO
build_dir=${TMPDIR:-/tmp}/rodperc-mutants
jobs=2
timeout_s=900
only=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    -*) echo "mutants.sh: unknown option $1" >&2; exit 2 ;;
    *) only+=("$1"); shift ;;
  esac
done

patches=()
for p in "$repo"/scripts/mutants/*.patch; do
  name=$(basename "$p" .patch)
  if [ ${#only[@]} -gt 0 ]; then
    keep=0
    for o in "${only[@]}"; do [ "$o" = "$name" ] && keep=1; done
    [ $keep = 1 ] || continue
  fi
  patches+=("$p")
done
[ ${#patches[@]} -gt 0 ] || { echo "mutants.sh: no patch selected" >&2; exit 2; }

if [ -n "$(git -C "$repo" status --porcelain --untracked-files=no)" ]; then
  echo "mutants.sh: note: uncommitted changes are not in the scratch copy (it is HEAD)" >&2
fi

mkdir -p "$build_dir"
build_dir=$(cd "$build_dir" && pwd)
src=$build_dir/src
bld=$build_dir/build
head=$(git -C "$repo" rev-parse HEAD)
if [ -e "$src/.git" ]; then
  # Only files that differ from the previous run change: the rebuild stays incremental.
  git -C "$src" checkout --quiet --force --detach "$head"
else
  git -C "$repo" worktree prune
  git -C "$repo" worktree add --quiet --detach "$src" "$head"
fi
# Configured every run: a test file added since the last run is a new target.
cmake -S "$src" -B "$bld" -DCMAKE_BUILD_TYPE=Release >/dev/null

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

tests_of() { sed -n '1s/^# tests:[[:space:]]*//p' "$1"; }
what_of() { sed -n '2s/^#[[:space:]]*//p' "$1"; }

# The build targets a list of tests needs.
targets_of() {
  local t out=()
  for t in "$@"; do
    case "$t" in
      test_*) out+=("${t%%:*}") ;;
      *) out+=(rodperc) ;;  # Python and MPI tests drive the CLI binary
    esac
  done
  printf '%s\n' "${out[@]}" | sort -u
}

build() {
  # shellcheck disable=SC2046
  cmake --build "$bld" -j"$jobs" --target $(targets_of "$@") >"$build_dir/build.log" 2>&1
}

# Runs one test; returns its status (124 on timeout).
run_test() {
  local t=$1 log=$2
  case "$t" in
    test_*)
      local exe=${t%%:*} filter='*'
      [ "$exe" != "$t" ] && filter=${t#*:}
      # In a subshell that does not exec the test (the command after it), so that the
      # shell's note of a crash goes to the log too.
      (timeout "$timeout_s" "$bld/tests/$exe" --gtest_fail_fast --gtest_brief=1 \
        --gtest_filter="$filter"; exit $?) >"$log" 2>&1
      ;;
    py_*)
      local file=${t%%:*} k=()
      [ "$file" != "$t" ] && k=(-k "${t#*:}")
      (cd "$src" && RODPERC_BIN="$bld/rodperc" RODPERC_SOURCE_DIR="$src" \
        timeout "$timeout_s" /usr/bin/python3 "tests/py/${file#py_}.py" -f "${k[@]}") >"$log" 2>&1
      ;;
    *)
      (cd "$bld" && timeout "$timeout_s" ctest --stop-on-failure -R "^${t}\$") >"$log" 2>&1
      ;;
  esac
}

# Tests of every selected patch, once each, on the unmutated tree.
all_tests=()
for p in "${patches[@]}"; do
  read -r -a ts <<<"$(tests_of "$p")"
  [ ${#ts[@]} -gt 0 ] || { echo "mutants.sh: $(basename "$p") names no tests" >&2; exit 2; }
  all_tests+=("${ts[@]}")
done
mapfile -t all_tests < <(printf '%s\n' "${all_tests[@]}" | sort -u)
echo "baseline: building and running ${#all_tests[@]} tests on the unmutated tree"
build "${all_tests[@]}" || { echo "mutants.sh: the unmutated tree does not build ($build_dir/build.log)" >&2; exit 1; }
for t in "${all_tests[@]}"; do
  if ! run_test "$t" "$build_dir/baseline.log"; then
    echo "mutants.sh: $t fails without any mutant ($build_dir/baseline.log)" >&2
    exit 1
  fi
done

killed=0
survived=()
invalid=()
printf '%-34s %-9s %6s  %s\n' mutant result secs "caught by"
for p in "${patches[@]}"; do
  name=$(basename "$p" .patch)
  read -r -a ts <<<"$(tests_of "$p")"
  t0=$(date +%s)
  if ! git -C "$src" apply "$p"; then
    invalid+=("$name (does not apply)")
    printf '%-34s %-9s %6s  %s\n' "$name" INVALID - "the patch does not apply to HEAD"
    continue
  fi
  result=SURVIVED
  by="-"
  if ! build "${ts[@]}"; then
    result=INVALID
    by="does not compile ($build_dir/build.log)"
  else
    for t in "${ts[@]}"; do
      rc=0
      run_test "$t" "$build_dir/$name.log" || rc=$?
      if [ $rc -ne 0 ]; then
        result=KILLED
        by=$t
        [ $rc -eq 124 ] && by="$t (timeout)"
        [ $rc -gt 128 ] && by="$t (crashed)"
        break
      fi
    done
  fi
  git -C "$src" apply -R "$p"
  case $result in
    KILLED) killed=$((killed + 1)) ;;
    SURVIVED) survived+=("$name: $(what_of "$p")") ;;
    INVALID) invalid+=("$name ($by)") ;;
  esac
  printf '%-34s %-9s %6s  %s\n' "$name" "$result" $(($(date +%s) - t0)) "$by"
done

valid=$((killed + ${#survived[@]}))
echo
echo "score: $killed / $valid mutants killed ($((valid > 0 ? 100 * killed / valid : 0))%)"
if [ ${#survived[@]} -gt 0 ]; then
  echo "survivors:"
  printf '  %s\n' "${survived[@]}"
fi
if [ ${#invalid[@]} -gt 0 ]; then
  echo "invalid (not scored; fix the patch):"
  printf '  %s\n' "${invalid[@]}"
fi
[ ${#survived[@]} -eq 0 ] && [ ${#invalid[@]} -eq 0 ]
