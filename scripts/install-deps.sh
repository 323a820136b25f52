#!/usr/bin/env bash
# Installs every Debian 12 package bpmcal needs to build, test and run.
# Idempotent; run as root (or with sudo available). Used by the README's
# Quick start and by .ci/run, so nothing installed by hand is ever relied on.
#   --build-only   only what building needs (deploy/container/Containerfile uses it)
#   --container    also the container tools of scripts/build-container.sh (docs/deploy.md)
set -euo pipefail
build_only=0 container=0
for arg in "$@"; do
  case "$arg" in
    --build-only) build_only=1 ;;
    --container) container=1 ;;
    *) echo "install-deps: unknown argument $arg" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev libfmt-dev libsqlite3-dev sqlite3 libnlopt-cxx-dev libnlopt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libomp-dev python3
  libssl-dev openssl
  python3-matplotlib
  libcpp-httplib-dev
)
# Test-only: tests/deploy (systemd-analyze, a one-node Slurm, manifest and metrics checks),
# the format check (clang-format 14, scripts/check-format.sh), the fuzz targets (clang 14 with
# libFuzzer, ASan and UBSan: scripts/fuzz.sh) and the dashboard's browser test (headless
# chromium driven over DevTools by python3-websocket; fonts-liberation for the text).
test_packages=(
  systemd slurm-wlm slurmctld slurmd slurm-client munge
  python3-yaml python3-kubernetes python3-prometheus-client
  clang-format clang libclang-rt-14-dev
  chromium fonts-liberation python3-websocket
)
((build_only)) || packages+=("${test_packages[@]}")
# Opt-in (ctest -L container): an image build from the Debian archive without a registry.
# runc beside podman's crun: crun 1.8 refuses hosts with a cgroup v1/v2 hybrid.
container_packages=(podman mmdebstrap runc uidmap)
((container)) && packages+=("${container_packages[@]}")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
