#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this verbatim):
#   1. install the Debian packages,
#   2. a Release build with warnings as errors, its tests, and a short smoke run of wrinkles_bench,
#   3. an AddressSanitizer + UndefinedBehaviorSanitizer build running the same tests.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== release build (warnings as errors)"
cmake -S . -B build/ci-release -DCMAKE_BUILD_TYPE=Release -DWRINKLES_WERROR=ON
cmake --build build/ci-release -j"$jobs"
ctest --test-dir build/ci-release --output-on-failure -j"$jobs"
build/ci-release/bench/wrinkles_bench --benchmark_filter='weights/10000/' --benchmark_min_time=0.05

echo "== sanitizer build (ASan + UBSan)"
cmake -S . -B build/ci-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWRINKLES_WERROR=ON \
  -DWRINKLES_SANITIZE=ON -DWRINKLES_BUILD_BENCH=OFF
cmake --build build/ci-sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/ci-sanitize --output-on-failure -j"$jobs"
