#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build-fuzz/ and runs each
# for SECONDS (default 20). Exit status: 0 when no target found a crash, leak or property
# violation; otherwise the failing target's status (crash-*/leak-* inputs are kept in
# build-fuzz/artifacts/). Corpora persist in build-fuzz/corpus/ between runs.
#   scripts/fuzz.sh 20          # CI (scripts/test.sh runs it when CI=true)
#   scripts/fuzz.sh 600         # a longer run; see docs/performance.md "Fuzzing"
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-20}
dir=${BPMCAL_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DBPMCAL_FUZZ=ON \
  -DBPMCAL_SERVICE=OFF -DBPMCAL_TESTS=OFF -DBPMCAL_BENCH=OFF -DBPMCAL_CUDA=OFF >/dev/null
cmake --build "$dir" -j 2 --target bpmcal_fuzz_spec bpmcal_fuzz_result
mkdir -p "$dir/artifacts"
status=0
for target in spec result; do
  corpus="$dir/corpus/$target"
  mkdir -p "$corpus"
  seeds=()
  if [[ $target == spec ]]; then
    while IFS= read -r f; do seeds+=("$f"); done < <(find examples -name '*.json' | sort)
    # A seed directory of its own, so libFuzzer reads the example files as inputs.
    mkdir -p "$dir/seeds/spec"
    cp -f "${seeds[@]}" "$dir/seeds/spec/" 2>/dev/null || true
    seeds=("$dir/seeds/spec")
  fi
  echo "== fuzzing $target for ${secs} s"
  set +e
  "$dir/fuzz/bpmcal_fuzz_$target" -max_total_time="$secs" -print_final_stats=1 \
    -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$dir/artifacts/$target-" "$corpus" "${seeds[@]}" \
    > "$dir/fuzz-$target.log" 2>&1
  rc=$?
  set -e
  grep -E '^stat::|^#[0-9]+ *DONE|ERROR|SUMMARY|property violated' "$dir/fuzz-$target.log" || true
  if ((rc != 0)); then
    echo "fuzz target $target failed (exit $rc); log: $dir/fuzz-$target.log" >&2
    status=$rc
  fi
done
exit "$status"
