#!/usr/bin/env bash
# Debian 12 packages for building MUSEN's command-line simulator (CMusen) with its CUDA code
# (bench/musen/build-musen.sh). Kept apart from scripts/install-deps.sh on purpose: CI never
# builds MUSEN. The CUDA toolkit itself (nvcc >= 12, /usr/local/cuda) is not a Debian package
# here and must already be installed. Idempotent; run as root or with sudo available.
set -euo pipefail
packages=(build-essential cmake ninja-build git zlib1g-dev libprotobuf-dev protobuf-compiler
  binutils python3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || { echo "musen install-deps: all present"; exit 0; }
sudo=""; ((EUID)) && sudo=sudo
$sudo apt-get update
$sudo apt-get install -y --no-install-recommends "${missing[@]}"
