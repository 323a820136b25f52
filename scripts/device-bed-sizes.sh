#!/usr/bin/env bash
# Issue 12's preparation and compaction figures for the three bed sizes: beds of 100, 125 and
# 150 coarse 14-particle beads (bench/beds/die_diameter.py's coarse14 bead, D 16.8 mm, seed SEED)
# are prepared and then compacted at 100x the paper's piston speed
# (bench/beds/coarse14_speedup100.json) on BACKEND, one after the other, so each wall time is
# that bed's alone (on cpu the three sizes run at once, one thread each, on separate cores;
# JOBS=1 runs them one after the other).
# A table of particles, steps, wall time and us/step is printed last and written to
# $OUT/beds-BACKEND.txt (or ./device-out).
#
#   scripts/device-bed-sizes.sh PACK_DIR cpu|cuda [SEED] [LIMIT_S per bed and step]
# PACK_DIR holds bin/bpmcal-sim (scripts/pack-device.sh) or is a build folder's solver/ parent
# (SIM=build/solver/bpmcal-sim overrides it).
set -uo pipefail
pack=$(cd "${1:?usage: device-bed-sizes.sh PACK_DIR cpu|cuda [SEED] [LIMIT_S]}" && pwd)
backend=${2:?backend cpu or cuda}
seed=${3:-1}
limit=${4:-240}
out=${OUT:-$PWD/device-out}/beds-$backend
mkdir -p "$out"
sim=${SIM:-$pack/run.sh bpmcal-sim}
one() {  # one N: prepare then compact the N-bead bed; prints its table row
  local n=$1 d="$out/n$1"
  python3 -c "import sys, json; sys.path.insert(0, 'bench/beds'); import die_diameter as m; \
print(json.dumps(m.bed_spec($n, 16.8, $seed, 'coarse14'), indent=1))" > "$out/bed-n$n.json"
  timeout "$limit" $sim bed prepare "$out/bed-n$n.json" --out "$d/bed" --overwrite --quiet \
    --threads 1 --backend "$backend" > "$out/prepare-n$n.log" 2>&1 || echo "prepare n=$n rc=$?"
  [[ -f $d/bed/bed.bpmbed ]] || return 1
  timeout "$limit" $sim bed compact bench/beds/coarse14_speedup100.json --bed "$d/bed/bed.bpmbed" \
    --out "$d/compact" --overwrite --quiet --threads 1 --backend "$backend" \
    > "$out/compact-n$n.log" 2>&1 || echo "compact n=$n rc=$?"
  python3 - "$n" "$d" <<'PY'
import json, sys
n, d = sys.argv[1], sys.argv[2]
bed = json.load(open(d + "/bed/bed.json"))
fa = bed["facts"]
try:
    c = json.load(open(d + "/compact/summary.json"))["facts"]
    comp = "%9s %8.1f %8.1f  %s" % (c["steps"], c["wall_time_s"],
                                    1e6 * c["wall_time_s"] / int(c["steps"]), c["stop_reason"])
except (OSError, KeyError):
    comp = "compaction missing"
print("%4s %6d %6d  %8.2f %8.1f %6s  %s" % (n, int(fa["particles"]), int(fa["bonds"]),
      1e3 * fa["height_max_m"], bed["wall_time_s"], fa.get("settled", False), comp))
PY
}
export -f one; export out seed limit sim backend
{
  echo "beads particles bonds  H0[mm] prep_wall_s settled  compact_steps wall_s us/step stop"
  if [[ $backend == cpu ]]; then
    printf '%s\n' 100 125 150 | xargs -P "${JOBS:-3}" -I{} bash -c 'one {}'
  else
    for n in 100 125 150; do one "$n"; done
  fi
} | tee "$out/../beds-$backend.txt"
