#!/usr/bin/env bash
# The demo calibration, one command: starts a coordinator on a fresh SQLite file and local CPU
# workers, submits examples/demo/campaign.json (recover E_b and E_p of the coarse bead from a
# synthetic experiment the solver made at known values), watches it, prints the recovered
# values next to the true ones and writes the plots.
#
#   examples/demo/run.sh [OUT]            (default out/demo; needs a built tree, see README)
#
# Environment: BPMCAL_BUILD_DIR (default build), BPMCAL_DEMO_WORKERS (default 2, one thread
# each), BPMCAL_DEMO_MAX_EVALUATIONS (override the campaign's budget, e.g. for a quick test),
# BPMCAL_DEMO_TOLERANCE_PCT (exit 1 when a recovered value is further off; default 5).
# Exit status: 0 recovered within the tolerance, 1 not, or the first failing step's status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${BPMCAL_BUILD_DIR:-$root/build}
[[ $build = /* ]] || build=$root/$build
out=${1:-out/demo}
workers=${BPMCAL_DEMO_WORKERS:-2}
for b in server/bpmcal-coordinator worker/bpmcal-worker client/bpmcal; do
  [[ -x $build/$b ]] || { echo "demo: $build/$b is not built (scripts/build.sh)" >&2; exit 2; }
done

rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
# The campaign and its CSVs travel together (the sources are relative to the campaign file).
cp -r "$here/data" "$out/data"
/usr/bin/python3 - "$here/campaign.json" "$out/campaign.json" \
    "${BPMCAL_DEMO_MAX_EVALUATIONS:-}" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
if sys.argv[3]:
    c["stop"]["max_evaluations"] = int(sys.argv[3])
json.dump(c, open(sys.argv[2], "w"), indent=1)
EOF

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

"$build/server/bpmcal-coordinator" --db "$out/bpmcal.db" --listen 127.0.0.1:0 \
    --port-file "$out/port" >"$out/coordinator.log" 2>&1 &
pids+=($!)
for _ in $(seq 600); do [[ -s $out/port ]] && break; sleep 0.1; done
[[ -s $out/port ]] || { echo "demo: the coordinator did not start:" >&2; cat "$out/coordinator.log" >&2; exit 1; }
export BPMCAL_SERVER=127.0.0.1:$(head -n1 "$out/port")
for i in $(seq "$workers"); do
  "$build/worker/bpmcal-worker" --id "demo-w$i" --threads 1 --poll-ms 1000 \
      >"$out/worker-$i.log" 2>&1 &
  pids+=($!)
done
echo "coordinator $BPMCAL_SERVER on $out/bpmcal.db, $workers workers (1 thread each)"

cli=$build/client/bpmcal
start=$(date +%s)
rc=0
"$cli" campaign submit "$out/campaign.json" --wait || rc=$?
elapsed=$(($(date +%s) - start))
((rc == 0)) || { echo "demo: the campaign did not succeed (exit $rc)" >&2; exit "$rc"; }
id=$("$cli" campaign list --json | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["campaigns"][-1]["id"])')
"$cli" campaign best "$id" --json >"$out/best.json"
BPMCAL_PLOT=${BPMCAL_PLOT:-$root/tools/bpmcal-plot} "$cli" campaign plot "$id" --out "$out/export"

echo
echo "campaign $id: ${elapsed} s wall with $workers workers"
/usr/bin/python3 - "$out/best.json" "$here/truth.json" "${BPMCAL_DEMO_TOLERANCE_PCT:-5}" <<'EOF' || rc=$?
import json, sys
best = json.load(open(sys.argv[1]))
truth = json.load(open(sys.argv[2]))["values"]
tol = float(sys.argv[3])
print(f"best trial {best['bestTrialId']}: objective 1 - R^2 = {best['bestObjective']:.3g}")
print(f"{'parameter':10} {'true':>12} {'recovered':>12} {'error':>8}")
ok = True
for p in best["best"]:
    true = truth[p["name"]]
    err = 100 * (p["value"] - true) / true
    ok = ok and abs(err) <= tol
    print(f"{p['name']:10} {true:12.5g} {p['value']:12.5g} {err:+7.2f}%")
print("recovered within %g %%" % tol if ok else "NOT recovered within %g %%" % tol)
sys.exit(0 if ok else 1)
EOF
echo "plots: $out/export/plots   database: $out/bpmcal.db"
echo "  sqlite3 -box $out/bpmcal.db 'SELECT * FROM trials_${id//-/_} ORDER BY objective LIMIT 5'"
exit "$rc"
