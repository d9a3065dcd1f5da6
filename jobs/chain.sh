#!/bin/bash
# Submits a chain of N dependent campaign jobs, for campaigns longer than the wall-time limit:
# each job resumes the store where the previous one stopped (afterany: a job killed at its
# wall-time limit still lets the next one start; --kill-on-invalid-dep=yes removes the rest of
# the chain if a job is cancelled). Jobs that find the campaign complete exit at once.
#   jobs/chain.sh N [sbatch options...]      e.g.  jobs/chain.sh 5 -A myacct -p compute
# SWEEP, STORE and RODPERC pass through the environment as in jobs/sweep.sbatch.
set -euo pipefail
n=${1:?usage: jobs/chain.sh N [sbatch options...]}
shift
[[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] || { echo "chain.sh: N must be a positive integer" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
jid=$(sbatch --parsable --export=ALL "$@" "$here/sweep.sbatch")
echo "submitted $jid (1/$n)"
for ((i = 2; i <= n; i++)); do
  jid=$(sbatch --parsable --export=ALL --dependency="afterany:${jid%%;*}" --kill-on-invalid-dep=yes "$@" "$here/sweep.sbatch")
  echo "submitted $jid ($i/$n, after the previous one)"
done
