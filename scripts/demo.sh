#!/usr/bin/env bash
# Quick start command 1: install dependencies, build, then generate the coarse version of the
# paper's alginate aerogel bead and compact it between plates until the stop force.
# Writes curve.csv, bond_stats.csv and summary.json into ${1:-out/coarse-aerogel}, and the
# pictures (PNG + SVG, tools/bpmcal-plot) into its plots/ folder.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build_dir=${BPMCAL_BUILD_DIR:-build}
out=${1:-out/coarse-aerogel}
rm -rf "$out"
"$build_dir/solver/bpmcal-sim" run examples/coarse-aerogel/spec.json --out "$out"
"$build_dir/solver/bpmcal-sim" plot "$out"
echo "Results in $out:"
ls -l "$out"
