#!/usr/bin/env bash
# Installs every Debian 12 package bpmcal needs to build, test and run.
# Idempotent; run as root (or with sudo available). Used by the README's
# Quick start and by .ci/run, so nothing installed by hand is ever relied on.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev libfmt-dev libsqlite3-dev sqlite3 libnlopt-cxx-dev libnlopt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libomp-dev python3
  libssl-dev
  clang libclang-rt-14-dev   # scripts/fuzz.sh: libFuzzer, ASan, UBSan (clang 14)
)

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
