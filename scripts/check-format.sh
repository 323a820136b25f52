#!/usr/bin/env bash
# Fails (exit 1) listing every tracked C++/CUDA file that differs from the repo's .clang-format
# (Debian 12's clang-format 14). Fix with: git ls-files '*.cc' '*.h' '*.cu' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check-format: clang-format not installed" >&2; exit 1; }
bad=0
while IFS= read -r f; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "not formatted: $f" >&2
    bad=1
  fi
done < <(git ls-files '*.cc' '*.h' '*.cu')
[ "$bad" -eq 0 ] && echo "check-format: every C++/CUDA file follows .clang-format"
exit "$bad"
