#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build-fuzz/ and runs each
# for SECONDS (default 60), or for RUNS executions each with --runs RUNS. Exit status: 0 when
# no target found a crash, leak or property violation; otherwise the failing target's status
# (crash-*/leak-* inputs are kept in build-fuzz/artifacts/). Corpora persist in
# build-fuzz/corpus/ between runs; each run's log is build-fuzz/fuzz-TARGET.log.
#   scripts/fuzz.sh                  # CI: 60 s per target (ctest label "fuzz", .ci/run)
#   scripts/fuzz.sh --runs 10000000  # the benchmark run of docs/performance.md "Fuzzing"
#   BPMCAL_FUZZ_TARGETS="spec" scripts/fuzz.sh 20
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time="${1:-60}")
if [[ "${1:-}" == --runs ]]; then limit=(-runs="${2:?--runs needs a count}"); fi
targets=(${BPMCAL_FUZZ_TARGETS:-spec result experiment_csv artifact})
dir=${BPMCAL_FUZZ_BUILD_DIR:-build-fuzz}
# BPMCAL_SERVICE=ON only for the wire types (bpmcal_grpc) the artifact target needs; only the
# fuzz targets and what they link are built.
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DBPMCAL_FUZZ=ON \
  -DBPMCAL_SERVICE=ON -DBPMCAL_TESTS=OFF -DBPMCAL_BENCH=OFF -DBPMCAL_CUDA=OFF > /dev/null
cmake --build "$dir" -j 2 --target "${targets[@]/#/bpmcal_fuzz_}"
mkdir -p "$dir/artifacts"
status=0
for target in "${targets[@]}"; do
  corpus="$dir/corpus/$target"
  seeds="$dir/seeds/$target"
  mkdir -p "$corpus" "$seeds"
  # Seeds: the project's own files of that kind, so the fuzzer starts from valid inputs.
  case $target in
    spec) find examples tests/fixtures -name '*.json' -exec cp -f {} "$seeds/" \; ;;
    experiment_csv)
      printf '\x00Time,Distance,Force\n0,0,0\n0.1,0.01,0\n0.2,0.02,0.5\n0.3,0.03,1.2\n' > "$seeds/comma"
      printf '\x12Time;Distance;Force;Rep\n0;0;0,1;1\n0,1;0,01;0,5;1\n0;0;0;2\n0,1;0,02;0,7;2\n' \
        > "$seeds/semicolon-rep" ;;
  esac
  echo "== fuzzing $target (${limit[*]})"
  set +e
  "$dir/fuzz/bpmcal_fuzz_$target" "${limit[@]}" -print_final_stats=1 \
    -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$dir/artifacts/$target-" "$corpus" "$seeds" \
    > "$dir/fuzz-$target.log" 2>&1
  rc=$?
  set -e
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)|^#[0-9]+ *DONE|^==[0-9]+== ERROR|SUMMARY|property violated' \
    "$dir/fuzz-$target.log" || true
  if ((rc != 0)); then
    echo "fuzz target $target failed (exit $rc); log: $dir/fuzz-$target.log" >&2
    status=$rc
  fi
done
exit "$status"
