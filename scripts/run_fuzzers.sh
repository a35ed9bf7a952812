#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) and runs each for a bounded
# time on a copy of its seed corpus. Usage: scripts/run_fuzzers.sh [SECONDS=60]
# A crash, leak, hang (-timeout) or sanitizer report fails the script (after
# every target has run); the offending input is left in build-fuzz/artifacts/
# to be added to the corpus.
# Environment: JOBS (build parallelism, default nproc), LLCTRACK_CMAKE_ARGS
# (extra configure flags, e.g. a compiler launcher), FUZZ_SEED (libFuzzer's
# -seed, default 1: the same inputs are tried on every run, so CI does not
# turn red at random; set another seed to explore further).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLLCTRACK_FUZZ=ON \
  -DLLCTRACK_BUILD_TESTS=OFF -DLLCTRACK_BUILD_BENCH=OFF ${LLCTRACK_CMAKE_ARGS:-} >/dev/null
targets=$(cd tests/fuzz && ls *_fuzz.cc | sed 's/\.cc$//')
cmake --build build-fuzz -j"${JOBS:-$(nproc)}" --target $targets >/dev/null
mkdir -p build-fuzz/artifacts
failed=()
for t in $targets; do
  name="${t%_fuzz}"
  work="build-fuzz/corpus/$name"
  rm -rf "$work" && mkdir -p "$work"
  [ -d "tests/fuzz/corpus/$name" ] && cp -r "tests/fuzz/corpus/$name/." "$work/"
  echo "fuzz: $t for ${seconds}s" >&2
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/tests/fuzz/$t" "$work" -max_total_time="$seconds" -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 \
      -max_len=65536 -artifact_prefix=build-fuzz/artifacts/"$name"- -print_final_stats=1 2>build-fuzz/"$t".log \
    || { tail -50 build-fuzz/"$t".log; echo "fuzz: $t FAILED" >&2; failed+=("$t"); continue; }
  grep -E "stat::number_of_executed_units" build-fuzz/"$t".log | sed "s/^/fuzz: $t /" >&2 || true
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in build-fuzz/artifacts/)" >&2
  exit 1
fi
echo "fuzz: all targets clean" >&2
