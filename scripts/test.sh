#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls this verbatim):
#   1. install the Debian packages, and check the C++ format (.clang-format),
#   2. a Release build with warnings as errors, its tests (the Python module's pytest suite and the
#      Blender add-on's headless test among them), and short smoke runs of the benchmarks,
#   3. an AddressSanitizer + UndefinedBehaviorSanitizer build running the same tests,
#   4. the installed package: headers self-contained, examples/consumer through find_package and
#      pkg-config, io and gl linked from the package, the Python package imported from the prefix
#      (scripts/check_install.sh);
#   5. the core alone (no io, gl, tools: CMake, g++, meshoptimizer and GoogleTest), and its tests under
#      ThreadSanitizer (the task API, the pool with several callers);
#   6. the core cross-built for aarch64 (portable kernels only) with its tests run under qemu-user, and
#      the core as a subproject of a C++23 parent (scripts/check_subproject.sh);
#   7. each fuzz target (clang's libFuzzer, with ASan + UBSan) for a bounded time from its seed corpus.
#   8. the source tree unchanged by all of it (every output in the build tree or a temporary folder).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== format (.clang-format; clang-format -i on a file fixes it)"
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror
echo "format: $(git ls-files '*.cpp' '*.h' | wc -l) C++ files as .clang-format says"

echo "== release build (warnings as errors)"
cmake -S . -B build/ci-release -DCMAKE_BUILD_TYPE=Release -DWRINKLES_WERROR=ON
cmake --build build/ci-release -j"$jobs"
ctest --test-dir build/ci-release --output-on-failure -j"$jobs"
build/ci-release/bench/wrinkles_bench --benchmark_filter='weights/10000/' --benchmark_min_time=0.05
build/ci-release/bench/wrinkles_gl_bench --benchmark_min_time=0.05
PYTHONPATH=build/ci-release/python /usr/bin/python3 bench/python_bench.py --smoke

echo "== install: the package as an engine sees it"
bash scripts/check_install.sh build/ci-release

echo "== the core alone, and under ThreadSanitizer"
cmake -S . -B build/ci-core -DCMAKE_BUILD_TYPE=Release -DWRINKLES_WERROR=ON -DWRINKLES_BUILD_IO=OFF -DWRINKLES_BUILD_BENCH=OFF
cmake --build build/ci-core -j"$jobs"
ctest --test-dir build/ci-core --output-on-failure -j"$jobs"
cmake -S . -B build/ci-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWRINKLES_WERROR=ON -DWRINKLES_TSAN=ON \
  -DWRINKLES_BUILD_IO=OFF -DWRINKLES_BUILD_BENCH=OFF
cmake --build build/ci-tsan -j"$jobs" --target wrinkles_core_tests
TSAN_OPTIONS=halt_on_error=1 build/ci-tsan/tests/wrinkles_core_tests --gtest_filter='ThreadPool*:WeightTasks*:StrainTasks*:Weights*:Strain.*'

echo "== the core on aarch64 (cross-built, tests under qemu-user), and as a subproject"
cmake -S . -B build/ci-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DCMAKE_BUILD_TYPE=Release \
  -DWRINKLES_WERROR=ON -DWRINKLES_BUILD_IO=OFF -DWRINKLES_BUILD_BENCH=OFF
cmake --build build/ci-aarch64 -j"$jobs"
ctest --test-dir build/ci-aarch64 --output-on-failure -j"$jobs"
bash scripts/check_subproject.sh

echo "== sanitizer build (ASan + UBSan)"
cmake -S . -B build/ci-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWRINKLES_WERROR=ON \
  -DWRINKLES_SANITIZE=ON -DWRINKLES_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
cmake --build build/ci-sanitize -j"$jobs"
# intercept_tls_get_addr=0: LeakSanitizer's tracking of dynamic TLS (__tls_get_addr) makes its tracer
# crash at exit in tool runs on Mesa (docs/architecture.md, "Sanitizer runs"); leak checking stays on.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:intercept_tls_get_addr=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/ci-sanitize --output-on-failure -j"$jobs"

echo "== fuzz targets (clang + libFuzzer, bounded)"
CXX=clang++ cmake -S . -B build/ci-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWRINKLES_FUZZ=ON \
  -DWRINKLES_BUILD_TESTS=OFF -DWRINKLES_BUILD_BENCH=OFF
cmake --build build/ci-fuzz -j"$jobs" --target png_fuzz gltf_fuzz rig_fuzz capture_fuzz topology_fuzz make_topology_seeds cli_fuzz
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
mkdir -p "$corpus/png" "$corpus/gltf" "$corpus/rig"
cp fuzz/corpus/rig/*.json fuzz/regressions/rig/* "$corpus/rig/"
cp fuzz/corpus/png/* "$corpus/png/"
cp fuzz/corpus/gltf/* fuzz/regressions/gltf/* "$corpus/gltf/"
# Real files as seeds too: the self-contained .glb files of Debian's assimp-testmodels.
find /usr/share/assimp/models/glTF2 -name '*.glb' -size -200k -exec cp {} "$corpus/gltf/" \; 2>/dev/null || true
# A fixed seed and run count (about 30 s and 60 s here) make each run repeatable: CI sees what the
# developer saw. A crash fails the run and leaves the input as crash-* in this folder.
# A run prints its last 2 lines; a failing one its last 80, which hold the report (the sanitizer's
# message and stack) before the input's name, so that a crash seen only here can be read.
# fuzz_run LOG COMMAND...
fuzz_run() {
  local log=$1
  shift
  if ! "$@" > "$log" 2>&1; then
    tail -n 80 "$log"
    return 1
  fi
  tail -n 2 "$log"
}
# fuzz TARGET CORPUS RUNS MAX_LEN TIMEOUT [WHAT]
fuzz() {
  fuzz_run "$corpus/$1.log" build/ci-fuzz/fuzz/"$1" -seed=1 -runs="$3" -max_len="$4" -timeout="$5" \
    -rss_limit_mb=2048 "$corpus/$2"
  echo "fuzz: $1 ran $3 ${6:-inputs} without a crash"
}
fuzz png_fuzz png 2000000 8192 10
fuzz gltf_fuzz gltf 400000 65536 10
# Draco streams apart, for fewer inputs and a longer per-input limit: Debian's draco 1.5.5 loops over
# counts it reads from a malformed stream (its texture-coordinate orientations, up to 2^31) before it
# fails, so a mutated stream can take seconds (docs/conventions.md, "Draco").
mkdir -p "$corpus/gltf_draco" "$corpus/capture" "$corpus/topology"
cp fuzz/corpus/gltf_draco/* "$corpus/gltf_draco/"
fuzz gltf_fuzz gltf_draco 1500 65536 60 "Draco inputs"
fuzz rig_fuzz rig 300000 4096 10
cp fuzz/corpus/capture/* fuzz/regressions/capture/* "$corpus/capture/"
fuzz capture_fuzz capture 300000 8192 10
# Cooked topologies: seeds are real ones, written by fuzz/make_topology_seeds.cpp.
build/ci-fuzz/fuzz/make_topology_seeds "$corpus/topology"
fuzz topology_fuzz topology 2000000 65536 10
# The tool's commands in-process (fuzz/cli_fuzz.cpp): a line of arguments, then a file; seeds made
# here from the Blender export and a rig, a take and a PNG of the other corpora. Their CSV output is
# closed (-close_fd_mask=1).
mkdir -p "$corpus/cli"
seed() { { printf '%s\n' "$2"; cat "${3:-/dev/null}"; } > "$corpus/cli/$1"; }
seed inspect 'inspect @.glb --json' assets/blender/squash.glb
seed weights 'weights @.glb --time 0.5 --smoothing uniform --threads 2' assets/blender/squash.glb
seed weights_options 'weights @.glb --time 0.2 --temporal-attack 0.05 --temporal-release 0.1 --step 0.02 --measure edge --iterations 2 --power 1.5 --out w.csv' assets/blender/squash.glb
seed weights_sleeve 'weights sleeve.glb --time 1 --measure directional --gain-stretch 2 --weld-epsilon 1e-5'
seed composite_maps 'composite --base @.png --stretch stretch.png --compress compress.png --mask mask.png --weights 0.5,-0.5,1 --bits 16 --out o.png' "$(ls fuzz/corpus/png/*.png | head -n 1)"
printf '%s' '{"version":1,"mesh":{"file":"sleeve.glb"},"base_normal_map":"base.png","wrinkle_maps":{"stretch":"stretch.png","compress":"compress.png"},"masks":["mask.png"],"regions":[{"name":"a","mask":0,"channel":"r","weight":{"constant":0.5}}]}' > "$corpus/rig.json"
seed composite_rig 'composite --rig @.json --time 0.5 --top-k 1 --out o.png' "$corpus/rig.json"
seed composite_frames 'composite --rig @.json --frames 0:3 --fps 24 --out frames' "$corpus/rig.json"
seed rig_init 'rig init @.glb --out r.json --size 16' assets/blender/squash.glb
seed rig_init_capture 'rig init sleeve.glb --out r.json --size 16 --capture @.csv --capture-fps 30' "$(ls fuzz/corpus/capture/* | head -n 1)"
fuzz_run "$corpus/cli.log" build/ci-fuzz/fuzz/cli_fuzz -seed=1 -runs=8000 -max_len=16384 -timeout=20 \
  -rss_limit_mb=2048 -close_fd_mask=1 "$corpus/cli"
echo "fuzz: cli_fuzz ran 8000 command lines without a crash"

echo "== the source tree: the tests wrote nothing into it"
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  changed=$(git status --porcelain --untracked-files=all)
  if [ -n "$changed" ]; then
    echo "the tests changed the source tree (outputs belong in the build tree or a temporary folder):"
    echo "$changed"
    exit 1
  fi
  echo "source tree: unchanged"
fi
