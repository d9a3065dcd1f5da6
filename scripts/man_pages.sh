#!/usr/bin/env bash
# Man pages from the same help text as --help (help2man): rodperc.1 and rodperc-COMMAND.1 for
# every command `rodperc --help` lists. Called by the build (target man) when help2man is there.
#   scripts/man_pages.sh BIN OUTDIR
set -euo pipefail
bin=$1 out=$2
mkdir -p "$out"
help2man --no-info --no-discard-stderr --version-option=--version \
  --name="rod percolation through static beds of spheres (DEM), one task or whole campaigns" \
  --output="$out/rodperc.1" "$bin"
for cmd in $("$bin" --help | sed -n '/^commands:/,/^$/p' | awk 'NR > 1 && NF {print $1}'); do
  name=$("$bin" --help | awk -v c="$cmd" '$1 == c {$1 = ""; sub(/^ +/, ""); print}')
  help2man --no-info --no-discard-stderr --help-option="$cmd --help" --version-option=--version \
    --name="$name" --output="$out/rodperc-$cmd.1" "$bin"
  # help2man titles and names a page by the program; say which command it is.
  sed -i -e "s/^\.TH RODPERC /.TH RODPERC-${cmd^^} /" -e "/^\.SH NAME/{n;s/^rodperc /rodperc-$cmd /}" \
    "$out/rodperc-$cmd.1"
done
