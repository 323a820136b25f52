#!/usr/bin/env bash
# Quick start command 2: install dependencies, build, run the test suite (ctest).
# Long opt-in validations carry the ctest label "validate" and are excluded here; run them
# with: ctest --test-dir build -L validate
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build_dir=${BPMCAL_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j 2 -LE validate --timeout 600
# In CI also fuzz each libFuzzer target for ~20 s (issue 7; scripts/fuzz.sh builds them with
# clang in build-fuzz/, a few minutes on 2 cores the first time, then incremental).
if [[ "${CI:-}" == "true" ]]; then
  bash scripts/fuzz.sh "${BPMCAL_FUZZ_SECONDS:-20}"
fi
