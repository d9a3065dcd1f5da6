#!/bin/bash
# Run (or resume) a rodperc campaign with srun. Set the account and partition below (remove one
# '#' from each line) or pass them: sbatch -A ACCOUNT -p PARTITION jobs/sweep.sbatch
# Choose the sweep and store with environment variables:
#   SWEEP=sweeps/phase_diagram.json STORE=campaign.h5 sbatch jobs/sweep.sbatch
# Submitting the same job again resumes: finished tasks are kept, the rest runs.
##SBATCH --account=YOUR_ACCOUNT
##SBATCH --partition=YOUR_PARTITION
#SBATCH --job-name=rodperc-sweep
#SBATCH --ntasks=64
#SBATCH --time=24:00:00
#SBATCH --output=rodperc-sweep-%j.out
set -uo pipefail

SWEEP=${SWEEP:-sweeps/phase_diagram.json}
STORE=${STORE:-campaign.h5}
RODPERC=${RODPERC:-$(command -v rodperc || echo build/rodperc)}
# Field notes: a second open of a file the job holds is refused by HDF5's file
# locking; collective MPI-IO can hang under OMPIO, ROMIO does not.
export HDF5_USE_FILE_LOCKING=FALSE
export OMPI_MCA_io=${OMPI_MCA_io:-romio321}

# Stopping: scancel (or the time limit) makes srun send SIGTERM to every rank, a clean stop
# (running tasks finish if they can within Slurm's KillWait, exit 3); so does
# `scancel --signal=USR1 JOB`. If you replace srun with mpirun, send SIGUSR1 to mpirun instead:
# SIGTERM to mpirun kills the ranks (docs/campaigns.md, "Stopping a sweep"). A second job on the same
# STORE is refused (exit 1, naming the running one): one writer per store (STORE.lock).
srun "$RODPERC" sweep "$SWEEP" --store "$STORE" --progress-interval 60
rc=$?
case $rc in
  0) echo "rodperc: campaign $STORE complete" ;;
  3) echo "rodperc: stopped early; resubmit this job to finish $STORE" ;;
  4) echo "rodperc: finished with failed tasks: rodperc status $STORE" ;;
  1) echo "rodperc: runtime failure (another writer on $STORE, a full disk, an I/O error): see the line above" ;;
esac
exit $rc
