#!/usr/bin/env bash
# Times MUSEN's simulators on the paper bead in a pack made by bench/musen/pack.sh.
#   device-run.sh PACK
# Runs, in a scratch copy of the pack's scene (under $OUT/musen when $OUT is set, else a temp dir):
#   1. CMusen IMPORT_FROM_TEXT: scene.txt -> scene.mdem;
#   2. the GPU simulator (SIMULATOR_TYPE GPU) over GPU_END_TIME s of the compaction;
#   3. the CPU simulator (SIMULATOR_TYPE CPU, -threads=CPU_THREADS) over CPU_END_TIME s.
# Every line CMusen prints is stamped with the wall clock as it arrives ($EPOCHREALTIME; CMusen
# flushes each line). CMusen prints "Current time [s]: t" at every saving step, so
#   us/step = (wall at the last print - wall at the first print) / ((t_last - t_first) / dt),
# which leaves out start-up, scene loading and the first saving interval (the warm-up); the
# window [t_first, t_last] is printed with it. For the GPU the same figure is also given over the
# CPU's window, so both are compared on the same part of the compaction.
# A run that reaches its timeout gets SIGTERM (CMusen's handler ends the step loop and closes its
# files) and is measured over what it printed. Environment (defaults): GPU_END_TIME (the full compaction, scene-info.txt),
# CPU_END_TIME (a quarter of it), PRINTS (40 saving steps over the full compaction),
# CPU_THREADS (nproc), GPU_TIMEOUT (110 s), CPU_TIMEOUT (80 s), SKIP_GPU / SKIP_CPU (1 skips),
# KEEP_MDEM (1 keeps MUSEN's result files).
# Each run also monitors the piston force (piston-TYPE.csv); its last value is printed, and at the
# end of the CPU window for both, as a check that the run did the physics (GPU and CPU agree).
# Exit status: 0 when every run that was not skipped printed a figure and a positive piston
# force, else 1.
set -uo pipefail
[[ $# -eq 1 ]] || { echo "usage: $0 PACK" >&2; exit 2; }
pack=$(realpath "$1")
[[ -x "$pack/bin/CMUSEN" && -f "$pack/scene/scene.txt" ]] || { echo "device-run: $pack is not a pack" >&2; exit 2; }
export LD_LIBRARY_PATH="$pack/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
info() { awk -v k="$1" '$1 == k { print $2 }' "$pack/scene/scene-info.txt"; }
dt=$(info time_step_s); full=$(info full_end_time_s)
gpu_end=${GPU_END_TIME:-$full}
cpu_end=${CPU_END_TIME:-$(awk -v t="$full" 'BEGIN { printf "%.6g", t / 4 }')}
saving=$(awk -v t="$full" -v n="${PRINTS:-40}" 'BEGIN { printf "%.6g", t / n }')
if [[ -n "${OUT:-}" ]]; then work="$OUT/musen"; mkdir -p "$work"; else work=$(mktemp -d); fi
cp "$pack"/scene/* "$work"/
cd "$work" || exit 2
echo "== MUSEN on $(hostname), $(nproc) cores, pack $pack, work dir $work"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader
"$pack/bin/CMUSEN" -version 2>&1 | grep -E "Version|Build" | tr -s ' \t' ' '
[[ -f "$pack/MUSEN_COMMIT" ]] && echo "MUSEN source: msolids/musen $(cat "$pack/MUSEN_COMMIT")"
sed 's/^/scene: /' scene-info.txt

stamp() { while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done; }

# Prints "us/step over [t0, t1] s (N steps)" from a stamped log; $2: last model time to use.
rate() {
  awk -v dt="$dt" -v tmax="${2:-1e300}" '
    $2 == "Current" && $3 == "time" { t = $5 + 0; if (t > tmax * (1 + 1e-9)) next
      if (n == 0) { w0 = $1; t0 = t } w1 = $1; t1 = t; n++ }
    END { if (n < 2 || t1 <= t0) { print "no figure (fewer than two saving steps printed)"; exit 1 }
          steps = (t1 - t0) / dt
          printf "%.1f us/step over [%.6g, %.6g] s of model time (%d steps, %.1f s wall)\n",
                 (w1 - w0) * 1e6 / steps, t0, t1, steps + 0.5, w1 - w0 }' "$1"
}

"$pack/bin/CMUSEN" -script=import-script.txt > import.log 2>&1
if [[ ! -s scene.mdem ]]; then echo "device-run: IMPORT_FROM_TEXT failed:"; tail -20 import.log; exit 1; fi
status=0
run() {  # run TYPE END_TIME TIMEOUT [CMusen options]
  local type=$1 end=$2 limit=$3; shift 3
  sed -e "s/@TYPE@/$type/g" -e "s/@END_TIME@/$end/g" -e "s/@SAVING_STEP@/$saving/g" \
      -e "s/@RESULT@/result-$type.mdem/g" sim-script.in > "sim-$type.txt"
  echo "== $type simulator: END_TIME $end s, SAVING_STEP $saving s, timeout ${limit} s $*"
  local w0=$EPOCHREALTIME
  timeout -s TERM -k 10 "$limit" "$pack/bin/CMUSEN" -script="sim-$type.txt" "$@" 2>&1 | stamp > "sim-$type.log"
  local rc=${PIPESTATUS[0]} w1=$EPOCHREALTIME
  # ~0.3 MB per saved time point; only the logs and the piston CSV are kept (KEEP_MDEM=1 keeps it)
  [[ "${KEEP_MDEM:-0}" == 1 ]] || rm -f "result-$type.mdem"
  grep -E "GPU|Simulator type|Elapsed|rror|arning" "sim-$type.log" | cut -d' ' -f2- | head -20
  awk -v a="$w0" -v b="$w1" -v rc="$rc" 'BEGIN { printf "CMusen exit %d after %.1f s wall\n", rc, b - a }'
  if [[ $type == GPU ]] && ! grep -Eq "GPU name: +[^ ]" "sim-$type.log"; then
    # MUSEN checks no CUDA error: without a driver its cudaMallocHost buffers are null and it
    # segfaults copying the bonds to them (CSimplifiedSceneGPU::CUDABondsCPU2GPU).
    echo "$type: no figure: CMusen sees no CUDA device (no GPU name; exit $rc)"; status=1; return
  fi
  echo -n "$type: "; rate "sim-$type.log" || { status=1; return; }
  # MUSEN checks no CUDA error: a run whose kernels never ran reads zero force on the piston.
  echo -n "$type piston force: "
  force "piston-$type.csv" 1e300 || { echo "$type: no piston force: the run did no physics"; status=1; return; }
  measured+=" $type"
}
measured=""
# Prints the total piston force [N] of a monitor CSV at the last row with time <= $2.
force() {
  awk -F';' -v tmax="$2" 'NR > 1 && $1 + 0 <= tmax * (1 + 1e-9) { t = $1 + 0; fz = $5 + 0 }
    END { if (t == "") exit 1; printf "%.6g N at t = %.6g s\n", fz, t; exit !(fz > 0) }' "$1"
}
if [[ "${SKIP_GPU:-0}" != 1 ]] && ! nvidia-smi -L 2>/dev/null | grep -q "^GPU"; then
  echo "== GPU simulator: no figure: nvidia-smi lists no GPU on this host; running it anyway"
  status=1
fi
[[ "${SKIP_GPU:-0}" == 1 ]] || run GPU "$gpu_end" "${GPU_TIMEOUT:-110}"
[[ "${SKIP_CPU:-0}" == 1 ]] || run CPU "$cpu_end" "${CPU_TIMEOUT:-80}" -threads="${CPU_THREADS:-$(nproc)}"
if [[ "$measured" == " GPU CPU" ]]; then
  echo -n "GPU over the CPU window: "; rate sim-GPU.log "$cpu_end" || status=1
  echo -n "piston force at the CPU window's end: GPU "; force piston-GPU.csv "$cpu_end"
  echo -n "                                      CPU "; force piston-CPU.csv "$cpu_end"
fi
exit $status
