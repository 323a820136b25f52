#!/usr/bin/env bash
# Soak test of the job service (issue 7): N jobs while workers and the coordinator are killed
# with SIGKILL at random, bounded in time. Checks 0 lost (all N jobs SUCCEEDED), 0 duplicated
# (one result per job, N results), outputs bit-identical to an undisturbed run (each stored
# SimulationResult without its run facts - wall time, device, threads - hashes the same as a
# reference job run before the kills start), and PRAGMA integrity_check = ok at the end.
#   scripts/soak.sh N [SECONDS]     default N = 20, SECONDS = 300 (then it fails: not done)
# Uses the binaries in ${BPMCAL_BUILD_DIR:-build}; each job is examples/bonded-pair run for
# 20M steps. Everything lives in a temporary folder that is removed on success. Seeded by
# ${BPMCAL_SOAK_SEED:-$$} (printed) so a failing schedule can be repeated.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-20}
budget=${2:-300}
B=${BPMCAL_BUILD_DIR:-build}
seed=${BPMCAL_SOAK_SEED:-$$}
RANDOM=$seed
dir=$(mktemp -d /tmp/bpmcal-soak.XXXXXX)
addr="unix:$dir/run/bpmcal.sock"
db="$dir/soak.db"
# examples/bonded-pair run 5000 times longer (20M steps, ~2-4 s since the SIMD CPU kernels; 25
# times gave ~0.15 s jobs that ended before the first kill): long enough to be killed mid-run.
spec="$dir/spec.json"
python3 - examples/bonded-pair/spec.json "$spec" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["scenario"]["dynamic"]["end_time_s"] *= 5000
d["scenario"]["dynamic"]["output_times_s"] = [0, d["scenario"]["dynamic"]["end_time_s"]]
json.dump(d, open(sys.argv[2], "w"))
PY
workers=2
echo "soak: $n jobs, budget ${budget} s, seed $seed, in $dir"

cpid=""
declare -a wpid
start_coordinator() {
  "$B/server/bpmcal-coordinator" --db "$db" --listen "$addr" --lease-seconds 1 \
    --max-attempts 100 --log-level warn 2>>"$dir/coordinator.log" &
  cpid=$!
}
start_worker() {
  "$B/worker/bpmcal-worker" --server "$addr" --id "soak-$1" --threads 1 --poll-ms 200 \
    --report-retry-seconds 30 --log-level warn 2>>"$dir/worker-$1.log" &
  wpid[$1]=$!
}
stop_all() {
  for p in "${wpid[@]}" $cpid; do kill -9 "$p" 2>/dev/null || true; done
  for p in "${wpid[@]}" $cpid; do wait "$p" 2>/dev/null || true; done
}
trap stop_all EXIT
cli() { "$B/client/bpmcal" --server "$addr" "$@"; }
count() { sqlite3 -readonly "$db" "$1" 2>/dev/null || echo -1; }

start_coordinator
for ((i = 0; i < 600; i++)); do [[ -S "$dir/run/bpmcal.sock" ]] && break; sleep 0.05; done
if [[ ! -S "$dir/run/bpmcal.sock" ]]; then
  echo "soak: the coordinator did not start:" >&2
  cat "$dir/coordinator.log" >&2
  exit 1
fi
for ((w = 0; w < workers; w++)); do start_worker "$w"; done

# The reference: one job run to the end before anything is killed.
cli simulate "$spec" --name soak-ref --out "$dir/ref" >/dev/null 2>>"$dir/cli.log"
# Submissions happen before the kills too: a submission whose reply is lost to a coordinator
# kill would be retried under a new idempotency key, i.e. a second job by design of the CLI.
for ((i = 1; i <= n; i++)); do
  cli simulate "$spec" --name "soak-$i" --no-wait >/dev/null 2>>"$dir/cli.log"
done

start_s=$SECONDS
kills_w=0 kills_c=0
while true; do
  done_jobs=$(count "SELECT count(*) FROM jobs WHERE state = 3")  # JOB_STATE_SUCCEEDED
  ((done_jobs == n + 1)) && break
  if ((SECONDS - start_s > budget)); then
    echo "soak: FAILED: only $done_jobs of $((n + 1)) jobs succeeded within ${budget} s" >&2
    exit 1
  fi
  # A kill every 1-4 s: often enough to land mid-run and mid-upload, rarely enough that each
  # job finishes within a few attempts even on a loaded machine.
  sleep "$((1 + RANDOM % 3)).$((RANDOM % 10))"
  r=$((RANDOM % 10))
  if ((r < 6)); then
    w=$((RANDOM % workers))
    kill -9 "${wpid[$w]}" 2>/dev/null || true
    wait "${wpid[$w]}" 2>/dev/null || true
    start_worker "$w"
    kills_w=$((kills_w + 1))
  elif ((r < 8)); then
    kill -9 "$cpid" 2>/dev/null || true
    wait "$cpid" 2>/dev/null || true
    sleep "$((RANDOM % 3)).$((RANDOM % 10))"  # 0-2.9 s of downtime
    start_coordinator
    kills_c=$((kills_c + 1))
  fi
done
kill -TERM "$cpid"
wait "$cpid" || true
cpid=""

fail=0
check() {  # check NAME ACTUAL EXPECTED
  if [[ "$2" == "$3" ]]; then echo "soak: ok   $1 = $2"; else echo "soak: FAIL $1 = $2, expected $3" >&2; fail=1; fi
}
check "jobs" "$(count 'SELECT count(*) FROM jobs')" "$((n + 1))"
check "succeeded" "$(count 'SELECT count(*) FROM jobs WHERE state = 3')" "$((n + 1))"
check "results" "$(count 'SELECT count(*) FROM results')" "$((n + 1))"
check "jobs with more than one result" \
  "$(count 'SELECT count(*) FROM (SELECT job_id FROM results GROUP BY job_id HAVING count(*) > 1)')" 0
check "integrity_check" "$(count 'PRAGMA integrity_check')" ok
# Bit-identical outputs: hash each result without field 6 (RunFacts) of SimulationResult.
distinct=$(python3 - "$db" <<'PY'
import hashlib, sqlite3, sys
def varint(b, i):
    v = s = 0
    while True:
        c = b[i]; i += 1; v |= (c & 0x7F) << s; s += 7
        if c < 0x80: return v, i
def without_facts(b):
    out, i = bytearray(), 0
    while i < len(b):
        start = i
        key, i = varint(b, i)
        field, wire = key >> 3, key & 7
        if wire == 0: _, i = varint(b, i)
        elif wire == 1: i += 8
        elif wire == 5: i += 4
        elif wire == 2:
            n, i = varint(b, i); i += n
        else: raise ValueError("unexpected wire type %d" % wire)
        if field != 6: out += b[start:i]
    return bytes(out)
db = sqlite3.connect("file:%s?mode=ro" % sys.argv[1], uri=True)
hashes = {hashlib.sha256(without_facts(r[0])).hexdigest() for r in db.execute("SELECT result FROM results")}
print(len(hashes))
PY
)
check "distinct outputs (reference included)" "$distinct" 1
echo "soak: $kills_w worker kill -9s, $kills_c coordinator kill -9s in $((SECONDS - start_s)) s"
if ((fail)); then
  echo "soak: logs kept in $dir" >&2
  exit 1
fi
trap - EXIT
stop_all
rm -rf "$dir"
echo "soak: PASSED"
