#!/bin/bash
# bpmcal workers on one node of a Slurm allocation: one worker per GPU the allocation holds.
#   BPMCAL_SERVER=login1:7400 BPMCAL_WORKER_TOKEN=... \
#     sbatch --gpus-per-node=4 deploy/slurm/bpmcal-workers.sbatch
# More nodes: submit several (or an array, --array=1-8); each runs its own set of workers.
# The GPU count comes from the allocation (SLURM_GPUS_ON_NODE, else CUDA_VISIBLE_DEVICES);
# worker k gets CUDA_VISIBLE_DEVICES=<k-th allocated GPU>, --device 0, a share of the CPUs,
# and the id <host>:gpu<global index>, so a requeued job's workers register under the same ids.
# Requeue-friendly: a job a worker held when it died is re-run after its lease expires
# (results are recorded exactly once).
#
# Site settings: remove one '#' and fill in (lines starting '##' are ignored by sbatch).
##SBATCH --partition=gpu
##SBATCH --account=myproject
#SBATCH --job-name=bpmcal-workers
#SBATCH --nodes=1
#SBATCH --gpus-per-node=4
#SBATCH --cpus-per-gpu=4
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --signal=B:TERM@60
#
# Environment (sbatch exports the submitter's environment by default):
#   BPMCAL_SERVER        host:port of bpmcal-coordinator                       [required]
#   BPMCAL_WORKER_TOKEN  worker-role token (needed unless the coordinator is on loopback)
#   BPMCAL_WORKER_ARGS   further bpmcal-worker flags, e.g. "--tls-ca /etc/bpmcal/ca.pem"
#   BPMCAL_WORKER        the worker binary (default: bpmcal-worker from PATH)
#   BPMCAL_BACKEND       cuda (default) | cpu: CPU workers, one per allocated GPU slot
#                        (for sites without the CUDA backend, and the test in tests/deploy)
#   BPMCAL_DRAIN_SECONDS grace for the running job at SIGTERM (default 45; < the 60 above)
# Exit status: 0 when every worker stopped cleanly, 2 for a configuration error (no GPU in
# the allocation, BPMCAL_SERVER unset, or a worker exit 2), else the first worker failure.
set -uo pipefail

die() { echo "bpmcal-workers: $*" >&2; exit 2; }
[[ -n "${BPMCAL_SERVER:-}" ]] || die "set BPMCAL_SERVER=host:port of bpmcal-coordinator"
worker_bin=${BPMCAL_WORKER:-bpmcal-worker}
command -v "$worker_bin" > /dev/null || die "no worker binary '$worker_bin' (set BPMCAL_WORKER)"
backend=${BPMCAL_BACKEND:-cuda}
[[ $backend == cuda || $backend == cpu ]] || die "BPMCAL_BACKEND must be cuda or cpu"

# The GPUs of this node's allocation. CUDA_VISIBLE_DEVICES holds their indices (global ones
# without device cgroups, 0..n-1 with them); SLURM_GPUS_ON_NODE their count.
IFS=, read -r -a gpus <<< "${CUDA_VISIBLE_DEVICES:-}"
if ((${#gpus[@]} == 0)) && [[ -n "${SLURM_GPUS_ON_NODE:-}" ]]; then
  mapfile -t gpus < <(seq 0 $((SLURM_GPUS_ON_NODE - 1)))
fi
((${#gpus[@]} > 0)) || die "the allocation holds no GPU (submit with --gpus-per-node=N)"
if [[ -n "${SLURM_GPUS_ON_NODE:-}" ]] && ((SLURM_GPUS_ON_NODE != ${#gpus[@]})); then
  echo "bpmcal-workers: warning: SLURM_GPUS_ON_NODE=$SLURM_GPUS_ON_NODE but" \
       "CUDA_VISIBLE_DEVICES lists ${#gpus[@]}; using the list" >&2
fi
cpus=${SLURM_CPUS_ON_NODE:-${#gpus[@]}}
threads=$((cpus / ${#gpus[@]}))
((threads >= 1)) || threads=1
host=$(hostname -s)

pids=()
for gpu in "${gpus[@]}"; do
  if [[ $backend == cuda ]]; then
    id="$host:gpu$gpu"
    # shellcheck disable=SC2086  # BPMCAL_WORKER_ARGS is a list of flags
    CUDA_VISIBLE_DEVICES=$gpu "$worker_bin" --backend cuda --device 0 --id "$id" \
      --threads "$threads" --drain-seconds "${BPMCAL_DRAIN_SECONDS:-45}" \
      ${BPMCAL_WORKER_ARGS:-} &
  else
    id="$host:cpu$gpu"
    # shellcheck disable=SC2086
    "$worker_bin" --backend cpu --id "$id" --threads "$threads" \
      --drain-seconds "${BPMCAL_DRAIN_SECONDS:-45}" ${BPMCAL_WORKER_ARGS:-} &
  fi
  pids+=($!)
  echo "bpmcal-workers: started $id pid=$! threads=$threads backend=$backend" >&2
done

# --signal=B:TERM@60 (and scancel) give this shell SIGTERM: pass it on so that every worker
# drains (finishes or hands back its job) before Slurm's SIGKILL.
stop() {
  echo "bpmcal-workers: SIGTERM, draining ${#pids[@]} workers" >&2
  kill -TERM "${pids[@]}" 2> /dev/null
}
trap stop TERM INT

status=0
for pid in "${pids[@]}"; do
  # wait returns early (>128) when the trap runs; wait again for the real exit status.
  while :; do
    wait "$pid"
    rc=$?
    kill -0 "$pid" 2> /dev/null || break
  done
  if ((rc != 0 && status == 0)); then status=$rc; fi
done
echo "bpmcal-workers: all workers stopped, status $status" >&2
exit "$status"
