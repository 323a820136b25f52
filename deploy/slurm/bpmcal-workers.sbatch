#!/bin/bash
# One bpmcal-worker per GPU of the allocation; each task sees one GPU.
#   BPMCAL_SERVER=login1:7400 BPMCAL_WORKER_TOKEN=... sbatch deploy/slurm/bpmcal-workers.sbatch
# Requeue-friendly: a restarted worker registers again under the same id and continues; a
# job it held is re-run after its lease expires (results are recorded exactly once).
#SBATCH --job-name=bpmcal-workers
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=4
#SBATCH --gpus-per-task=1
#SBATCH --cpus-per-task=4
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --signal=B:TERM@60
set -euo pipefail
: "${BPMCAL_SERVER:?set BPMCAL_SERVER=host:port of bpmcal-coordinator}"
: "${BPMCAL_WORKER_TOKEN:?set BPMCAL_WORKER_TOKEN}"
# --signal=B:TERM@60 gives the batch shell SIGTERM 60 s before the time limit; forward it
# so that every worker drains (finishes or hands back its job) before Slurm kills it.
trap 'kill -TERM "$SRUN_PID" 2>/dev/null; wait "$SRUN_PID"' TERM
srun --kill-on-bad-exit=0 bash -c \
  'exec bpmcal-worker --backend cuda --device 0 --id "$(hostname):gpu${SLURM_LOCALID}" \
     --threads "${SLURM_CPUS_PER_TASK:-1}" --drain-seconds 45' &
SRUN_PID=$!
wait "$SRUN_PID"
