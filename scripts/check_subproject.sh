#!/usr/bin/env bash
# wrinkles as a subproject (add_subdirectory), as CI runs it: bash scripts/check_subproject.sh
# examples/subproject is a C++23 parent with its own `wrinkles` target. Checks that it configures,
# that its default build compiles the core and nothing else of wrinkles, that the program runs, and
# that wrinkles adds to the parent's cache exactly the entries docs/engine.md lists.
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
jobs=$(nproc 2>/dev/null || echo 2)

cmake -S "$source_dir/examples/subproject" -B "$work/alone" -DENGINE_WITH_WRINKLES=OFF > "$work/alone.log"
cmake -S "$source_dir/examples/subproject" -B "$work/with" > "$work/with.log" ||
  { cat "$work/with.log"; echo "check_subproject: the parent does not configure"; exit 1; }
entries() { grep -E '^[A-Za-z_][A-Za-z0-9_-]*(:[A-Z]+)?=' "$1/CMakeCache.txt" | grep -v '^ENGINE_WITH_WRINKLES' |
  sed -E 's/[:=].*//' | sort -u; }
added=$(comm -13 <(entries "$work/alone") <(entries "$work/with") | tr '\n' ' ')
# docs/engine.md's list ("Embedding the source tree"): what find_package(Threads) records, this project's options,
# meshoptimizer's location, and the three entries project() makes for any subproject.
expected="CMAKE_HAVE_LIBC_PTHREAD FIND_PACKAGE_MESSAGE_DETAILS_Threads WRINKLES_BUILD_BENCH WRINKLES_BUILD_GL WRINKLES_BUILD_IO WRINKLES_BUILD_PYTHON WRINKLES_BUILD_TESTS WRINKLES_BUILD_TOOLS WRINKLES_BUILD_VULKAN WRINKLES_FUZZ WRINKLES_INSTALL WRINKLES_SANITIZE WRINKLES_TSAN WRINKLES_WERROR meshoptimizer_DIR wrinkles_BINARY_DIR wrinkles_IS_TOP_LEVEL wrinkles_SOURCE_DIR "
[ "$added" = "$expected" ] ||
  { echo "check_subproject: wrinkles added to the parent's cache: $added(expected: $expected)"; exit 1; }
grep -q '^CMAKE_BUILD_TYPE:STRING=$' "$work/with/CMakeCache.txt" ||
  { echo "check_subproject: the parent's build type was changed"; exit 1; }

cmake --build "$work/with" -j"$jobs" > "$work/build.log" ||
  { tail -n 30 "$work/build.log"; echo "check_subproject: the parent does not build"; exit 1; }
built=$(find "$work/with/wrinkles-build" -name '*.a' -printf '%f\n' | sort | tr '\n' ' ')
[ "$built" = "libwrinkles_core.a " ] ||
  { echo "check_subproject: the parent's default build made $built(expected the core alone)"; exit 1; }
"$work/with/engine" > /dev/null
echo "check_subproject: a C++23 parent with its own 'wrinkles' target builds the core alone; cache: +$(echo $added | wc -w) entries, as documented"
