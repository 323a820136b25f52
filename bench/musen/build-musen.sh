#!/usr/bin/env bash
# Builds MUSEN's command-line simulator CMusen with its CUDA GPU simulator (no Qt, no GUI).
#   bench/musen/build-musen.sh MUSEN_SRC_DIR BUILD_DIR
# MUSEN_SRC_DIR: a writable MUSEN source tree (MUSEN's CMake run writes Version/Build*.h into it),
#   e.g. from the fetched snapshot:
#     mkdir -p SRC && git --git-dir=MIRROR archive HEAD CMakeLists.txt CMusen Databases Models \
#       Modules Version LICENSE | tar -x -C SRC
#   (only these paths: the snapshot lacks some large installer files, which the build never reads;
#   git archive still prints "invalid object ... Installers/..." once, and the listed paths are
#   complete: 430 files at e0ff360, as many as `git ls-tree -r HEAD` lists for them)
# BUILD_DIR: where CMake builds; the binary is BUILD_DIR/CMUSEN.
# Environment: MUSEN_COMMIT (the snapshot's commit, written to BUILD_DIR/MUSEN_COMMIT and packed),
#   JOBS (default 2), CUDA_ARCH (one architecture, default 90: H100), CUDA_HOME (default /usr/local/cuda).
# Needs bench/musen/install-deps.sh's packages and a CUDA toolkit. Nothing of MUSEN is copied
# into our repository.
set -euo pipefail
[[ $# -eq 2 ]] || { echo "usage: $0 MUSEN_SRC_DIR BUILD_DIR" >&2; exit 2; }
src=$(realpath "$1"); build=$(realpath -m "$2")
here=$(dirname "$(realpath "$0")")
[[ -f "$src/CMusen/CMusen.cpp" ]] || { echo "build-musen: $src is not a MUSEN source tree" >&2; exit 2; }
cuda=${CUDA_HOME:-/usr/local/cuda}
[[ -x "$cuda/bin/nvcc" ]] || { echo "build-musen: no nvcc at $cuda/bin/nvcc" >&2; exit 2; }
export PATH="$cuda/bin:$PATH"
# MUSEN's CMake run stamps the build with `git rev-parse` in the current directory, which inside
# another checkout (ours) gives that checkout's commit; GIT_DIR=/nonexistent leaves it empty
# (CMusen -version then names no commit; MUSEN_COMMIT below records the snapshot's).
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_CUDA_COMPILER_LAUNCHER=ccache)
fi
# BUILD_GUI=OFF: CMusen needs no Qt. INSTALL_AUX_DATA=OFF: nothing is installed.
GIT_DIR=/nonexistent cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DBUILD_GUI=OFF -DBUILD_CLI=ON -DINSTALL_AUX_DATA=OFF \
  -DCMAKE_CUDA_COMPILER="$cuda/bin/nvcc" -DCMAKE_CUDA_ARCHITECTURES="${CUDA_ARCH:-90}" \
  -DBPMCAL_MUSEN_CUDA_ARCH="${CUDA_ARCH:-90}" \
  -DCMAKE_PROJECT_INCLUDE="$here/musen-overrides.cmake" "${launcher[@]}"
# -k 0: on a failure, still build everything else (one pass shows every error)
cmake --build "$build" -j "${JOBS:-2}" --target CMUSEN -- -k 0
[[ -n "${MUSEN_COMMIT:-}" ]] && echo "$MUSEN_COMMIT" > "$build/MUSEN_COMMIT"
ls -l "$build/CMUSEN"
