#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DLLCTRACK_SANITIZE=ON, gcc) into build-asan and runs it with ctest. Any
# sanitizer report fails the test that triggered it: UBSan halts on the first
# error, ASan on its first, LSan reports leaks at exit. Leaks inside Mesa and
# LLVM (one-time llvmpipe initialisation) are suppressed in
# tests/sanitizer/lsan.supp. The bad-input table (BadInputsCli.*, some 850
# launches of the CLI, each exiting on its first check) runs only in the
# Release suite: its parsers' memory safety is the fuzzers' job (stage 3).
# Usage: scripts/run_sanitized_tests.sh [ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLLCTRACK_SANITIZE=ON \
  -DLLCTRACK_BUILD_BENCH=OFF ${LLCTRACK_CMAKE_ARGS:-} >/dev/null
cmake --build build-asan -j"${JOBS:-$(nproc)}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E '^BadInputsCli' "$@"
