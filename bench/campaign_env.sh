# Sourced by the campaign benches (campaign_scaling.sh, master_ceiling.sh, blocks_busy.sh) after
# `set -euo pipefail` and `cd` to the repository: Open MPI as root, no HDF5 file locking, and a
# scratch directory $d removed on exit.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 HDF5_USE_FILE_LOCKING=FALSE
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
