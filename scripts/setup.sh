#!/usr/bin/env bash
# Installs the Debian packages rodperc needs that are missing (apt-get update once, then
# apt-get install -y of only the absent ones). Safe to re-run; a no-op when all are present.
set -euo pipefail
# clang-14 and its runtimes build the fuzz targets (scripts/fuzz.sh): libclang-rt-14-dev holds the
# sanitizer and libFuzzer runtimes, which clang-14 only recommends (--no-install-recommends below leaves it out).
pkgs=(build-essential cmake git libopenmpi-dev openmpi-bin libhdf5-openmpi-dev hdf5-tools
      libeigen3-dev nlohmann-json3-dev libgtest-dev googletest libxxhash-dev libcgal-dev libxsimd-dev clang-format help2man bash-completion dpkg-dev
      clang-14 libclang-rt-14-dev libfuzzer-14-dev
      python3 python3-numpy python3-scipy python3-matplotlib python3-h5py
      python3-pandas python3-vtk9)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
