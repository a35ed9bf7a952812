#!/usr/bin/env bash
# Fails (exit 1, listing the files) when a tracked C++ file differs from
# .clang-format (Google base, 100 columns). `bash scripts/check_format.sh --fix`
# formats them in place instead.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cc' '*.h')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
clang-format --dry-run -Werror "${files[@]}"
