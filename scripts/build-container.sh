#!/usr/bin/env bash
# Builds the bpmcal image (deploy/container/Containerfile) from Debian packages only, without a
# container registry, and checks it: `bpmcal-worker --version` (and the three other binaries)
# run inside it. Run as root from anywhere; docs/deploy.md says what each step is for.
#
#   scripts/build-container.sh [--tag bpmcal:latest] [--jobs N] [--base-tar FILE] [--check-only]
#
# --check-only skips steps 1-2 and checks an image built before.
#
# 1. the Debian 12 base image: mmdebstrap makes a minimal bookworm root file system from the
#    Debian archive (or --base-tar reuses one) and `podman import` turns it into an image,
#    tagged as the Containerfile's FROM (docker.io/library/debian:12-slim) so the build never
#    pulls from a registry (on a host with registry access this step is optional);
# 2. podman build of the Containerfile (--jobs: compile jobs inside, default 2);
# 3. podman run of each binary's --version;
# Packages: scripts/install-deps.sh --container (podman, mmdebstrap, runc, uidmap).
# Exit: 0 built and checked; 77 no container engine can run here (the reason on stderr);
# 1 anything else.
set -euo pipefail
cd "$(dirname "$0")/.."
tag=bpmcal:latest jobs=2 base_tar="" check_only=0
while (($#)); do
  case "$1" in
    --tag) tag=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --base-tar) base_tar=$2; shift 2 ;;
    --check-only) check_only=1; shift ;;
    *) echo "build-container: unknown argument $1" >&2; exit 2 ;;
  esac
done
for tool in podman mmdebstrap; do
  command -v "$tool" >/dev/null || {
    echo "build-container: $tool not installed (scripts/install-deps.sh --container)" >&2
    exit 77
  }
done
work=$(mktemp -d /tmp/bpmcal-container.XXXXXX)
trap 'rm -rf "$work"' EXIT

# Container settings of this build only (CONTAINERS_CONF), not the host's: no default ulimits
# (podman's defaults raise RLIMIT_NOFILE/NPROC, refused without CAP_SYS_RESOURCE), and runc
# where crun cannot run (crun 1.8 refuses a cgroup v1/v2 hybrid with v2 controllers).
printf '[containers]\ndefault_ulimits = []\n' >"$work/containers.conf"
export CONTAINERS_CONF="$work/containers.conf"
runtime=()

base=docker.io/library/debian:12-slim
if ! podman image exists "$base"; then
  if [[ -z "$base_tar" ]]; then
    base_tar="$work/bookworm.tar"
    echo "build-container: mmdebstrap bookworm (minimal, from the Debian archive)" >&2
    mmdebstrap --variant=apt --include=ca-certificates bookworm "$base_tar" >&2
  fi
  podman import "$base_tar" "$base" >/dev/null
fi

probe() { podman "$@" run --rm --network host "$base" true 2>"$work/probe.err"; }
if probe; then
  :
elif command -v runc >/dev/null && probe --runtime runc; then
  runtime=(--runtime runc)
else
  echo "build-container: no container can run here: $(tail -1 "$work/probe.err")" >&2
  exit 77
fi

((check_only)) || podman "${runtime[@]}" build --network host --pull=never --build-arg "JOBS=$jobs" \
  -f deploy/container/Containerfile -t "$tag" .
for bin in bpmcal-worker bpmcal-coordinator bpmcal bpmcal-sim; do
  out=$(podman "${runtime[@]}" run --rm --network host "$tag" "$bin" --version)
  echo "$bin in $tag: $out"
  [[ -n "$out" ]] || { echo "build-container: $bin --version printed nothing" >&2; exit 1; }
done
# 4. the service inside the image: a coordinator and a CPU worker, each in its own container
#    (host network, loopback TCP with role tokens), and the image's CLI submitting the
#    bonded-pair example; the job must succeed and its summary.json must be on the mounted volume.
data="$work/data"; mkdir -p "$data"; chmod 0777 "$data"
cp examples/bonded-pair/spec.json "$data/spec.json"; chmod 0644 "$data/spec.json"
port=$((20000 + RANDOM % 20000))
ct=client-$RANDOM wt=worker-$RANDOM
run_bg() { podman "${runtime[@]}" run -d --rm --network host -v "$data:/data" "$tag" "$@"; }
coord=$(run_bg bpmcal-coordinator --db /data/bpmcal.db --listen "127.0.0.1:$port" \
  --client-token "$ct" --worker-token "$wt")
worker=$(run_bg bpmcal-worker --server "127.0.0.1:$port" --token "$wt")
trap 'podman stop -t 5 "$worker" "$coord" >/dev/null 2>&1; rm -rf "$work"' EXIT
status=0
podman "${runtime[@]}" run --rm --network host -v "$data:/data" "$tag" \
  bpmcal --server "127.0.0.1:$port" --token "$ct" simulate /data/spec.json --out /data/out \
  || status=$?
if ((status != 0)) || ! grep -q '"stop_reason"' "$data/out/summary.json" 2>/dev/null; then
  echo "build-container: the job in the image did not succeed (exit $status)" >&2
  podman logs "$coord" >&2 || true
  podman logs "$worker" >&2 || true
  exit 1
fi
echo "service in $tag: coordinator + worker containers ran the bonded-pair job:" \
  "$(grep -m1 -o '"stop_reason": *"[A-Z_]*"' "$data/out/summary.json")"
podman image inspect "$tag" --format 'image {{.Id}} {{.Size}} bytes' 2>/dev/null || true
