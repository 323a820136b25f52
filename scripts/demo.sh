#!/usr/bin/env bash
# Quick start command 1: install dependencies, build, then run the demo calibration
# (examples/demo/run.sh): a coordinator on a fresh SQLite file and two local CPU workers
# recover the bond and particle moduli of the coarse aerogel bead from a synthetic experiment,
# print the recovered values next to the true ones and draw the plots into
# ${1:-out/demo}/export/plots (PNG + SVG).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec examples/demo/run.sh "${1:-out/demo}"
