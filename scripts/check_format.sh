#!/usr/bin/env bash
# The C++ sources follow .clang-format (Google style, 100 columns): part of the test command.
# Prints the files that differ and exits 1; `scripts/check_format.sh --fix` rewrites them.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files 'src/*.cpp' 'src/*.hpp' 'src/*.in' 'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp' 'bench/*.hpp' | grep -v '\.in$')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  echo "format: ${#bad[@]} files differ from .clang-format (scripts/check_format.sh --fix): ${bad[*]}" >&2
  exit 1
fi
echo "format: ${#files[@]} files follow .clang-format"
