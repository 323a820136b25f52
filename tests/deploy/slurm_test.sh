#!/usr/bin/env bash
# deploy/slurm/bpmcal-workers.sbatch on a real one-node Slurm (slurmctld + slurmd + munged
# started here, private config, free ports, two fake GPUs) against a real coordinator:
#   1. `sbatch --gpus-per-node=2` with BPMCAL_BACKEND=cpu starts exactly two workers, with
#      the ids <host>:cpu0 and <host>:cpu1 taken from the allocation's GPU indices and one
#      thread each (2 CPUs / 2 GPUs); both register with the coordinator;
#   2. a job submitted with the CLI succeeds on one of them;
#   3. scancel -> the batch shell forwards SIGTERM, both workers drain and exit 0;
#   4. the CUDA backend (not built) makes the job end FAILED with exit code 2 at once,
#      not a restart loop.
# Usage: slurm_test.sh COORDINATOR WORKER CLI SBATCH_SCRIPT SPEC. Exit 77 (ctest SKIP) with a
# reason when Slurm cannot run here (not root, packages missing, daemons do not come up).
set -uo pipefail
coord=$1 worker=$2 cli=$3 script=$4 spec=$5
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; dump; exit 1; }
[[ $(id -u) -eq 0 ]] || skip "slurmd needs root"
for b in slurmctld slurmd sbatch scontrol scancel sinfo munged munge unmunge python3; do
  command -v "$b" > /dev/null || skip "$b not installed (scripts/install-deps.sh)"
done
[[ -r /etc/munge/munge.key ]] || skip "no /etc/munge/munge.key (package munge)"

tmp=$(mktemp -d /tmp/bpmcal-slurm.XXXXXX)
chmod 0755 "$tmp"
pids=()
cleanup() {
  for f in "$tmp"/run/slurmd.pid "$tmp"/run/slurmctld.pid "$tmp"/munge/munged.pid; do
    [[ -s $f ]] && kill "$(cat "$f")" 2> /dev/null
  done
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  wait 2> /dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
dump() {
  for f in "$tmp"/log/*.log "$tmp"/job*.out "$tmp"/coordinator.log; do
    [[ -f $f ]] && { echo "--- $f"; tail -n 40 "$f"; }
  done
}
# Waits until `cmd` succeeds, at most $1 s (a deadline, never a synchronisation sleep).
wait_for() {
  local deadline=$((SECONDS + $1)); shift
  until "$@"; do ((SECONDS < deadline)) || return 1; sleep 0.2; done
}

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
ctld_port=$(free_port) slurmd_port=$(free_port)
while [[ $slurmd_port == "$ctld_port" ]]; do slurmd_port=$(free_port); done

# munged on a private socket, as the munge user (it refuses to run as root).
mkdir -p "$tmp/munge" "$tmp/run" "$tmp/log" "$tmp/state" "$tmp/spool"
chown munge:munge "$tmp/munge"
chmod 0755 "$tmp/munge"
runuser -u munge -- munged --socket="$tmp/munge/munge.socket" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed" \
  > "$tmp/log/munged-start.log" 2>&1 || skip "munged does not start: $(cat "$tmp/log/munged-start.log")"
wait_for 10 bash -c "munge -S '$tmp/munge/munge.socket' -n | unmunge -S '$tmp/munge/munge.socket' > /dev/null 2>&1" ||
  skip "munge credentials do not round-trip"

cat > "$tmp/slurm.conf" <<CONF
ClusterName=bpmcaltest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0
SlurmdParameters=config_overrides
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ReturnToService=2
KillWait=30
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
GresTypes=gpu
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000 Gres=gpu:2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
# Two fake GPUs: each File must be a distinct existing character device.
printf 'AutoDetect=off\nName=gpu File=/dev/null\nName=gpu File=/dev/zero\n' > "$tmp/gres.conf"
export SLURM_CONF=$tmp/slurm.conf
slurmctld -f "$SLURM_CONF" > "$tmp/log/ctld-start.log" 2>&1 || skip "slurmctld does not start"
slurmd -f "$SLURM_CONF" -N localhost > "$tmp/log/slurmd-start.log" 2>&1 || skip "slurmd does not start"
wait_for 30 bash -c 'sinfo -h -o %T 2> /dev/null | grep -qx idle' ||
  skip "the node never became idle: $(sinfo -h -o '%T %E' 2>&1 | head -1)"

# The coordinator on loopback (no tokens needed), port picked by the kernel.
"$coord" --db "$tmp/bpmcal.db" --listen 127.0.0.1:0 --port-file "$tmp/port" --lease-seconds 5 \
  > "$tmp/coordinator.log" 2>&1 &
pids+=($!)
wait_for 30 test -s "$tmp/port" || fail "coordinator did not write its port"
server=127.0.0.1:$(cat "$tmp/port")
host=$(hostname -s)

job_state() { scontrol show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }
job_exit() { scontrol show job "$1" 2> /dev/null | grep -o ' ExitCode=[0-9:]*' | cut -d= -f2; }
workers_json() { "$cli" --server "$server" workers --json 2> /dev/null; }

# ---- 1. two CPU workers sized from a two-GPU allocation ----
J=$(BPMCAL_SERVER=$server BPMCAL_WORKER=$worker BPMCAL_BACKEND=cpu BPMCAL_DRAIN_SECONDS=5 \
    sbatch --parsable --gpus-per-node=2 --cpus-per-gpu=1 --time=10 -o "$tmp/job1.out" "$script") ||
  fail "sbatch refused the script"
registered() { local w; w=$(workers_json) && [[ $w == *"$host:cpu0"* && $w == *"$host:cpu1"* ]]; }
wait_for 120 registered || fail "workers $host:cpu0 and $host:cpu1 did not register: $(workers_json)"
n=$(grep -c 'bpmcal-workers: started ' "$tmp/job1.out")
[[ $n -eq 2 ]] || fail "expected 2 workers in the batch job, log shows $n"
grep -q "started $host:cpu0 pid=[0-9]* threads=1 backend=cpu" "$tmp/job1.out" ||
  fail "worker 0 not started with one thread"

# ---- 2. a job runs on one of them ----
"$cli" --server "$server" simulate "$spec" --out "$tmp/result" --name slurm-smoke \
  > "$tmp/simulate.out" 2>&1 || fail "simulate: $(cat "$tmp/simulate.out")"
ran_on=$("$cli" --server "$server" jobs --json | python3 -c '
import json, sys
jobs = json.load(sys.stdin).get("jobs", [])
print(" ".join(j.get("workerId", "") for j in jobs
               if str(j.get("state", "")).upper().replace("JOB_STATE_", "") == "SUCCEEDED"))')
[[ $ran_on == "$host:cpu0" || $ran_on == "$host:cpu1" ]] || fail "job ran on '$ran_on'"

# ---- 3. scancel drains both workers; the batch shell exits 0 ----
scancel "$J"
ended() { local s; s=$(job_state "$J"); [[ -n $s && $s != RUNNING && $s != PENDING && $s != COMPLETING ]]; }
wait_for 120 ended || fail "job $J still $(job_state "$J") after scancel"
grep -q 'SIGTERM, draining 2 workers' "$tmp/job1.out" || fail "SIGTERM not forwarded"
grep -q 'all workers stopped, status 0' "$tmp/job1.out" || fail "workers did not exit 0"

# ---- 4. the CUDA backend is not built: exit 2, FAILED, no loop ----
J2=$(BPMCAL_SERVER=$server BPMCAL_WORKER=$worker sbatch --parsable --gpus-per-node=1 \
     --cpus-per-gpu=1 --time=5 -o "$tmp/job2.out" "$script") || fail "sbatch (cuda)"
finished2() { local s; s=$(job_state "$J2"); [[ $s == FAILED || $s == COMPLETED ]]; }
wait_for 120 finished2 || fail "cuda job $J2 still $(job_state "$J2")"
[[ $(job_state "$J2") == FAILED && $(job_exit "$J2") == 2:0 ]] ||
  fail "cuda job: $(job_state "$J2") exit $(job_exit "$J2"), expected FAILED 2:0"
grep -q 'event=bad_backend' "$tmp/job2.out" || fail "no bad_backend line from the worker"
[[ $(grep -c 'event=bad_backend' "$tmp/job2.out") -eq 1 ]] || fail "the worker was restarted"
echo "PASS: slurm job $J ran 2 CPU workers ($host:cpu0, $host:cpu1), job on $ran_on; cuda job $J2 FAILED 2:0"
