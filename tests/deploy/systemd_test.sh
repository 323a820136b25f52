#!/usr/bin/env bash
# cmake --install into a scratch prefix, then check the installed systemd units:
#   - systemd-analyze verify passes (the ExecStart binaries exist where the units point),
#   - systemd-analyze security --offline=yes rates every unit <= 4 (also with the TLS drop-in),
#   - no unit restarts on a configuration exit code: RestartPreventExitStatus names 2 (and 7
#     for workers, token refused) and Restart= is not "always",
#   - the layout the units and docs promise (binaries, docs, deploy files) is there.
# Usage: systemd_test.sh BUILD_DIR. Exit 77 (ctest SKIP) when systemd-analyze is missing.
set -euo pipefail
build=$1
command -v systemd-analyze > /dev/null || { echo "SKIP: no systemd-analyze"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
fail() { echo "FAIL: $*"; exit 1; }

for f in bin/bpmcal-coordinator bin/bpmcal-worker bin/bpmcal share/doc/bpmcal/service.md \
         share/doc/bpmcal/README.md share/bpmcal/deploy/bpmcal-workers.sbatch \
         share/bpmcal/deploy/bpmcal.yaml share/bpmcal/deploy/Containerfile \
         share/bpmcal/deploy/bpmcal-coordinator-tls.conf share/bpmcal/deploy/worker.env.example \
         lib/systemd/system/bpmcal-coordinator.service lib/systemd/system/bpmcal-worker@.service \
         lib/systemd/system/bpmcal-worker-cpu.service; do
  [[ -e $prefix/$f ]] || fail "cmake --install did not install $f"
done
[[ -x $prefix/share/bpmcal/deploy/bpmcal-workers.sbatch ]] || fail "sbatch script not executable"

units=$prefix/lib/systemd/system
# The installed units point at this prefix, not at the source tree's /usr/local.
for u in "$units"/*.service; do
  grep -q "^ExecStart=$prefix/bin/bpmcal-" "$u" || fail "$(basename "$u"): ExecStart not in $prefix/bin"
  grep -q "/usr/local/" "$u" && fail "$(basename "$u"): still names /usr/local"
done

# Instances of the template, as systemctl would load them.
work=$tmp/units
mkdir -p "$work/bpmcal-coordinator.service.d"
cp "$units"/*.service "$work/"
cp "$work/bpmcal-worker@.service" "$work/bpmcal-worker@0.service"
grep -q "^ExecStart=$prefix/bin/bpmcal-coordinator" "$prefix/share/bpmcal/deploy/bpmcal-coordinator-tls.conf" ||
  fail "TLS drop-in: ExecStart not rewritten to $prefix/bin"
cp "$prefix/share/bpmcal/deploy/bpmcal-coordinator-tls.conf" "$work/bpmcal-coordinator.service.d/tls.conf"
check=(bpmcal-coordinator.service bpmcal-worker@0.service bpmcal-worker-cpu.service)

( cd "$work" && systemd-analyze verify "${check[@]/#/./}" ) > "$tmp/verify.log" 2>&1 || {
  cat "$tmp/verify.log"; fail "systemd-analyze verify"; }
# verify exits 0 on some warnings; treat any output about our units as a failure.
if grep -i "bpmcal" "$tmp/verify.log"; then fail "systemd-analyze verify warned"; fi

# systemd 252 compares --threshold with the exposure in tenths (a printed 1.4 fails
# --threshold=13, passes 14), so 40 means 4.0; the printed value is checked as well.
for u in "${check[@]}"; do
  out=$(cd "$work" && systemd-analyze security --offline=yes --threshold=40 "./$u" 2>&1) || {
    echo "$out" | grep -E "✗|Overall"; fail "$u: exposure above 4"; }
  level=$(echo "$out" | grep -o 'exposure level for [^:]*: [0-9.]*' | awk '{print $NF}')
  [[ -n $level ]] && awk -v l="$level" 'BEGIN { exit !(l <= 4.0) }' || fail "$u: level '$level'"
  echo "$u: exposure $level"
done

for u in "${check[@]}"; do
  f=$work/$u
  grep -Eq '^Restart=(on-failure|on-abnormal|no)$' "$f" || fail "$u: Restart= must not restart a clean or config exit"
  grep -Eq '^RestartPreventExitStatus=.*\b2\b' "$f" || fail "$u: RestartPreventExitStatus lacks 2"
done
# Issue 7 item 8: the system-wide coordinator serves every user of the host; it must not
# start without tokens (also under the TLS drop-in, which replaces ExecStart).
sed -n '/^ExecStart=/,/[^\\]$/p' "$work/bpmcal-coordinator.service" | grep -q -- '--require-tokens' ||
  fail "coordinator unit: ExecStart lacks --require-tokens"
sed -n '/^ExecStart=./,/[^\\]$/p' "$work/bpmcal-coordinator.service.d/tls.conf" | grep -q -- '--require-tokens' ||
  fail "TLS drop-in: ExecStart lacks --require-tokens"
for u in bpmcal-worker@0.service bpmcal-worker-cpu.service; do
  grep -Eq '^RestartPreventExitStatus=.*\b7\b' "$work/$u" || fail "$u: RestartPreventExitStatus lacks 7"
done
# The GPU template may open its own GPU and nothing else beyond the driver's control nodes.
grep -q '^DeviceAllow=/dev/nvidia%i rw$' "$units/bpmcal-worker@.service" || fail "GPU DeviceAllow"
grep -q '^DevicePolicy=closed$' "$units/bpmcal-worker@.service" || fail "GPU DevicePolicy"
echo PASS
