#!/usr/bin/env bash
# Packs MUSEN's CMusen (built by bench/musen/build-musen.sh) with the paper bead for a GPU host.
#   bench/musen/pack.sh BUILD_DIR OUT_DIR
# OUT_DIR (replaced; e.g. .devpack/musen, ignored by git) gets
#   bin/CMUSEN, lib/    scripts/pack-device.sh's pack of CMUSEN: stripped, with every shared
#                       library it loads (ldd) except the C library family (libc, libm,
#                       libpthread, libdl, librt, ld-linux) and the driver (libcuda, libnvidia*),
#                       which the GPU host provides (and its run.sh, unused here);
#   scene/              bench/musen/bead_to_musen.py's output for SPEC: bpmcal's own bead
#                       (`bpmcal-sim generate`), the import and simulator scripts;
#   device-run.sh       the timing script: bash OUT_DIR/device-run.sh OUT_DIR.
# Environment: SPEC (default bench/cuda/paper_bead_0p3.json: the paper bead, 0.3 m/s, dt 5e-8 s),
# BPMCAL_SIM (default build/solver/bpmcal-sim of this checkout). Refuses a pack over 60 MiB.
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 BUILD_DIR OUT_DIR" >&2; exit 2; }
here=$(dirname "$(realpath "$0")")
repo=$(realpath "$here/../..")
build=$(realpath "$1"); out=$(realpath -m "$2")
bin="$build/CMUSEN"
[[ -x "$bin" ]] || { echo "pack: no $bin (bench/musen/build-musen.sh)" >&2; exit 2; }
spec=${SPEC:-$repo/bench/cuda/paper_bead_0p3.json}
sim=${BPMCAL_SIM:-$repo/build/solver/bpmcal-sim}
[[ -x "$sim" ]] || { echo "pack: no bpmcal-sim at $sim (build target bpmcal-sim or set BPMCAL_SIM)" >&2; exit 2; }

rm -rf "$out"; mkdir -p "$out/scene"
# bin/CMUSEN and lib/, both stripped, without the C library family and the driver.
"$repo/scripts/pack-device.sh" "$out" "$bin"
"$sim" generate "$spec" --out "$out/scene/bead-scene.json"
python3 "$here/bead_to_musen.py" --spec "$spec" --scene "$out/scene/bead-scene.json" --out "$out/scene"
rm "$out/scene/bead-scene.json"
cp "$spec" "$out/scene/bpmcal-spec.json"
cp "$here/device-run.sh" "$out/device-run.sh"
[[ -f "$build/MUSEN_COMMIT" ]] && cp "$build/MUSEN_COMMIT" "$out/MUSEN_COMMIT"
echo "pack: libraries: $(ls "$out/lib" | tr '\n' ' ')"
size=$(du -sb "$out" | cut -f1)
echo "pack: $out, $((size / 1024)) KiB"
((size < 60 * 1024 * 1024)) || { echo "pack: over 60 MiB" >&2; exit 1; }
