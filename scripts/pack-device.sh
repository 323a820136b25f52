#!/usr/bin/env bash
# Packs built binaries with the shared libraries they need, for running on a GPU machine
# that has the CUDA driver but not our Debian packages (the device tool's `carry`).
#
#   scripts/pack-device.sh OUT_DIR BINARY [BINARY...]
#
# OUT_DIR/bin holds the binaries, OUT_DIR/lib every library ldd resolves except the C
# runtime and the CUDA driver (those must come from the target machine), OUT_DIR/run.sh runs
# a packed binary with LD_LIBRARY_PATH set: OUT_DIR/run.sh bpmcal_bench_solver --flag ...
# The packed binaries and libraries are stripped (the carry limit); keep build/ for
# symbolised backtraces. bench/musen/pack.sh packs MUSEN's CMusen with this script too.
set -euo pipefail
out=${1:?usage: pack-device.sh OUT_DIR BINARY...}
shift
mkdir -p "$out/bin" "$out/lib"
# Libraries the target machine must provide itself: glibc's pieces and the GPU driver.
skip='^(linux-vdso|ld-linux|libc\.so|libm\.so|libdl\.so|libpthread\.so|librt\.so|libcuda\.so|libnvidia)'
for bin in "$@"; do
  cp -L "$bin" "$out/bin/"
  # Symbols off: the device tool carries at most 64 MiB (the whole pack: ~61 MB -> ~53 MB).
  strip --strip-unneeded "$out/bin/${bin##*/}"
  ldd "$bin" | awk '/=> \//{print $1" "$3}' | while read -r name path; do
    [[ $name =~ $skip ]] && continue
    [[ -e "$out/lib/$name" ]] && continue
    cp -L "$path" "$out/lib/$name"
    strip --strip-unneeded "$out/lib/$name"
  done
done
cat > "$out/run.sh" <<'RUN'
#!/usr/bin/env bash
here=$(cd "$(dirname "$0")" && pwd)
exe=$1; shift
LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" exec "$here/bin/$exe" "$@"
RUN
chmod +x "$out/run.sh"
du -sh "$out"
