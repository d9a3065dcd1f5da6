#!/bin/bash
# A campaign job that requeues itself until the campaign is done. Slurm sends SIGUSR1 to this
# script some minutes before the wall-time limit (--signal=B:USR1@SECONDS; it may arrive up to
# a minute earlier than asked); the script forwards it to rodperc, which starts no new task,
# lets running ones finish, and exits with code 3. The job then requeues itself and the next
# run resumes the store. Tasks still running at the wall-time limit are the only loss.
# (Under mpirun instead of srun, forward SIGUSR1 to mpirun: it passes SIGUSR1/SIGUSR2 to every
# rank, while SIGTERM to mpirun kills them.)
# Set account and partition (remove one '#') or pass them to sbatch (-A, -p).
##SBATCH --account=YOUR_ACCOUNT
##SBATCH --partition=YOUR_PARTITION
#SBATCH --job-name=rodperc-requeue
#SBATCH --ntasks=64
#SBATCH --time=24:00:00
#SBATCH --signal=B:USR1@600
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=rodperc-requeue-%j.out
set -uo pipefail

SWEEP=${SWEEP:-sweeps/phase_diagram.json}
STORE=${STORE:-campaign.h5}
RODPERC=${RODPERC:-$(command -v rodperc || echo build/rodperc)}
MAX_RESTARTS=${MAX_RESTARTS:-50}
export HDF5_USE_FILE_LOCKING=FALSE
export OMPI_MCA_io=${OMPI_MCA_io:-romio321}

stop_requested=0
forward_stop() {
  stop_requested=1
  echo "rodperc-requeue: SIGUSR1: asking rodperc to stop after its running tasks"
  [ -n "${srun_pid:-}" ] && kill -USR1 "$srun_pid" 2>/dev/null
}
trap forward_stop USR1

if [ -f "$STORE" ]; then args=(--resume "$STORE"); else args=("$SWEEP" --store "$STORE"); fi
srun "$RODPERC" sweep "${args[@]}" --progress-interval 60 &
srun_pid=$!
# `wait` returns early when a trapped signal arrives: wait again until srun has exited.
while :; do
  wait "$srun_pid"; rc=$?
  kill -0 "$srun_pid" 2>/dev/null || break
done

restarts=${SLURM_RESTART_COUNT:-0}
if [ "$rc" -eq 3 ] || { [ "$stop_requested" -eq 1 ] && [ "$rc" -ne 0 ] && [ "$rc" -ne 4 ]; }; then
  if [ "$restarts" -ge "$MAX_RESTARTS" ]; then
    echo "rodperc-requeue: $restarts restarts, giving up (MAX_RESTARTS)"; exit 1
  fi
  echo "rodperc-requeue: campaign unfinished (rc $rc): requeueing job $SLURM_JOB_ID (restart $((restarts + 1)))"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
fi
echo "rodperc-requeue: rodperc exited with $rc"
exit "$rc"
