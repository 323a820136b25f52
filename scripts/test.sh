#!/usr/bin/env bash
# Quick start command 2: install dependencies, build, run the test suite (ctest).
# Long opt-in validations would carry the ctest label "validate" and are excluded here (run
# them with: ctest --test-dir build -L validate). None exists yet: every physics test is fast
# enough for this suite (README.md, "Build options and tests").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build_dir=${BPMCAL_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j 2 -LE validate --timeout 600
