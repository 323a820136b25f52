#!/usr/bin/env bash
# Fails (exit 1) listing every tracked C++/CUDA file that differs from the repo's .clang-format
# (Debian 12's clang-format 14). Fix with: git ls-files '*.cc' '*.h' '*.cu' | xargs clang-format -i
# One clang-format process per 100 files (one per file cost ~45 s of CPU, most of it start-up).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check-format: clang-format not installed" >&2; exit 1; }
report=$(git ls-files -z '*.cc' '*.h' '*.cu' |
  xargs -0 -n 100 clang-format --dry-run --Werror 2>&1 >/dev/null || true)
# Each difference is reported as "FILE:LINE:COL: error: code should be clang-formatted".
bad=$(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$report" | cut -d: -f1 | sort -u || true)
if [[ -n $bad ]]; then
  sed 's/^/not formatted: /' <<<"$bad" >&2
  exit 1
fi
if grep -q . <<<"$report"; then  # clang-format failed some other way (unreadable file, ...)
  echo "check-format: clang-format failed:" >&2
  echo "$report" >&2
  exit 1
fi
echo "check-format: every C++/CUDA file follows .clang-format"
