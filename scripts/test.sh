#!/usr/bin/env bash
# Quick start command 2: install dependencies, build, run the test suite (ctest).
# Long opt-in validations carry the ctest label "validate" and are excluded here (run them
# with: ctest --test-dir build -L validate). The only one is the container image build
# (deploy_container_image, also label "container"; docs/deploy.md): every physics test is fast
# enough for this suite (README.md, "Build options and tests").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build_dir=${BPMCAL_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j 2 -LE validate --timeout 600
