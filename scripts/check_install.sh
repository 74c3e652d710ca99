#!/usr/bin/env bash
# The installed package as an engine sees it (the embedding contract, docs/architecture.md), as CI runs it:
#   bash scripts/check_install.sh BUILD_DIR
# Installs BUILD_DIR into a fresh prefix; compiles each installed header on its own (self-contained);
# builds examples/consumer with find_package(wrinkles) and runs it; builds the same program through
# pkg-config; links a program against wrinkles::io and wrinkles::gl from the package. Nothing from
# the source tree is on the include path.
set -euo pipefail
build=$1
source_dir=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"

for header in $(cd "$prefix/include" && find wrinkles -name '*.h' | sort); do
  echo "#include \"$header\"" | g++ -std=c++20 -fsyntax-only -Wall -Werror -I"$prefix/include" -x c++ - ||
    { echo "check_install: $header is not self-contained"; exit 1; }
done
echo "check_install: $(cd "$prefix/include" && find wrinkles -name '*.h' | wc -l) installed headers compile on their own"
# The application layer (a character with its parts, maps and settings) is not installed API.
if [ -e "$prefix/include/wrinkles/io/character.h" ]; then echo "check_install: the application layer's character.h is installed"; exit 1; fi

cmake -S "$source_dir/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer.log"
cmake --build "$work/consumer" > "$work/consumer-build.log"
"$work/consumer/consumer"
# A C++17 consumer: wrinkles::core carries cxx_std_20 as a usage requirement, so CMake raises it.
cmake -S "$source_dir/examples/consumer" -B "$work/consumer17" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_STANDARD=17 > "$work/consumer17.log"
cmake --build "$work/consumer17" > "$work/consumer17-build.log" ||
  { echo "check_install: a C++17 consumer does not build"; cat "$work/consumer17-build.log"; exit 1; }
# The package's shader folder is under the prefix (not the build's or a bare /share path).
grep -qx -- "-- wrinkles shaders: $prefix/share/wrinkles/shaders" "$work/consumer.log" ||
  { echo "check_install: wrinkles_SHADER_DIR is not the installed prefix's shader folder"; grep shaders "$work/consumer.log"; exit 1; }
test -f "$prefix/share/wrinkles/shaders/wrinkles_gpu.h" || { echo "check_install: no layout header beside the shaders"; exit 1; }

# pkg-config pins no language standard: the consumer picks its own (C++23 here).
pc() { PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config "$@"; }
if pc --cflags wrinkles | grep -q -- '-std='; then echo "check_install: wrinkles.pc pins -std"; exit 1; fi
g++ -std=c++23 "$source_dir/examples/consumer/main.cpp" -o "$work/pc_consumer" $(pc --cflags --libs wrinkles)
"$work/pc_consumer" > /dev/null
echo "check_install: the consumer builds and runs through find_package (C++20 and C++17) and through pkg-config (C++23)"

if [ -f "$prefix/lib/libwrinkles_gl.a" ]; then
  mkdir -p "$work/gl_consumer"
  cat > "$work/gl_consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(gl_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(wrinkles REQUIRED COMPONENTS core io gl)
add_executable(gl_consumer main.cpp)
target_link_libraries(gl_consumer PRIVATE wrinkles::gl wrinkles::io)
# The GL layer alone: it takes core types, so it links without io (no glTF, Draco or PNG library).
add_executable(gl_only gl_only.cpp)
target_link_libraries(gl_only PRIVATE wrinkles::gl)
CMAKE
  cat > "$work/gl_consumer/gl_only.cpp" <<'CPP'
#include "wrinkles/gl/renderer.h"
#include "wrinkles/gl/texture.h"
int main() {
  wr::gl::Renderer renderer;  // constructed and destroyed without a context
  const unsigned char texel[3] = {128, 128, 255};
  const wr::ImageView view{texel, 1, 1, 3, 8, 0};
  return view.width == 1 ? 0 : 1;
}
CPP
  cat > "$work/gl_consumer/main.cpp" <<'CPP'
#include <cstdio>
#include <string>
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/gltf.h"
int main(int argc, char** argv) {
  wr::io::Scene scene;
  const wr::Status status = wr::io::load_gltf(argv[argc - 1], scene);
  std::printf("%s\n", status ? "loaded" : status.message.c_str());
  wr::gl::Renderer renderer;  // constructed and destroyed without a context: links wrinkles::gl and epoxy
  return status ? 0 : 1;
}
CPP
  cmake -S "$work/gl_consumer" -B "$work/gl_consumer/build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/gl.log"
  cmake --build "$work/gl_consumer/build" > "$work/gl-build.log"
  "$work/gl_consumer/build/gl_consumer" "$source_dir/assets/blender/sleeve.glb" > /dev/null
  "$work/gl_consumer/build/gl_only"
  if pc --libs --static wrinkles-gl | grep -qE 'wrinkles_io|tinygltf|draco|png'; then
    echo "check_install: wrinkles-gl.pc pulls in the io layer"; exit 1
  fi
  # The same program through the io and gl pkg-config modules.
  g++ -std=c++20 "$work/gl_consumer/main.cpp" -o "$work/gl_consumer/pc_gl" $(pc --cflags --libs wrinkles-gl wrinkles-io)
  "$work/gl_consumer/pc_gl" "$source_dir/assets/blender/sleeve.glb" > /dev/null
  echo "check_install: a program links wrinkles::io and wrinkles::gl from the package (find_package and pkg-config), and one links wrinkles::gl alone"
fi

# Vulkan: the contract's example host against the installed headers and SPIR-V, and a program that
# links wrinkles::vk from the package (lavapipe; leak checks do not apply: a release build).
if [ -f "$prefix/lib/libwrinkles_vk.a" ]; then
  for f in face_weights gather_weights strain_finish deform deform_float; do
    test -f "$prefix/share/wrinkles/shaders/spirv/$f.comp.spv" || { echo "check_install: no SPIR-V of $f installed"; exit 1; }
    test -f "$prefix/share/wrinkles/shaders/hlsl/$f.comp.hlsl" || { echo "check_install: no HLSL of $f installed"; exit 1; }
    [ "$f" = deform ] || test -f "$prefix/share/wrinkles/shaders/msl/$f.comp.metal" || { echo "check_install: no MSL of $f installed"; exit 1; }  # Metal: no double
  done
  cmake -S "$source_dir/examples/vulkan" -B "$work/vulkan" -DCMAKE_PREFIX_PATH="$prefix" > "$work/vulkan.log"
  cmake --build "$work/vulkan" > "$work/vulkan-build.log"
  "$work/vulkan/wrinkles_vulkan_example" "$prefix/share/wrinkles/shaders/spirv" | grep -q " 0 differ from the CPU core" ||
    { echo "check_install: examples/vulkan against the package differs from the CPU"; exit 1; }
  mkdir -p "$work/vk_consumer"
  cat > "$work/vk_consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(vk_consumer LANGUAGES CXX)
find_package(wrinkles REQUIRED COMPONENTS core vk)
add_executable(vk_consumer main.cpp)
target_link_libraries(vk_consumer PRIVATE wrinkles::vk)
CMAKE
  cat > "$work/vk_consumer/main.cpp" <<'CPP'
#include <cstdio>
#include <vector>
#include "wrinkles/vk/compute.h"
int main() {
  // A triangle squashed to half its height: s = 0.5 at every vertex.
  const std::vector<uint32_t> indices = {0, 1, 2};
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0}, squashed = {0, 0, 0, 1, 0, 0, 0, 0.5f, 0};
  wr::Topology topology;
  if (!wr::build_topology(topology, indices, rest.data(), 3, 0)) return 1;
  wr::Status error;
  auto context = wr::vk::Context::create(error);
  if (!context) return std::printf("%s\n", error.message.c_str()), 1;
  wr::vk::ComputeMesh mesh(*context);
  std::vector<float> weights;
  if (!mesh.upload(topology, {}) || !mesh.update(squashed.data(), 0, {}) || !mesh.read_weights(weights)) return 1;
  return weights == std::vector<float>{0.5f, 0.5f, 0.5f} ? 0 : 1;
}
CPP
  cmake -S "$work/vk_consumer" -B "$work/vk_consumer/build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/vk.log"
  cmake --build "$work/vk_consumer/build" > "$work/vk-build.log"
  "$work/vk_consumer/build/vk_consumer" || { echo "check_install: wrinkles::vk from the package does not compute"; exit 1; }
  echo "check_install: examples/vulkan builds against the package and gives the CPU's weights from its SPIR-V; a program links wrinkles::vk; SPIR-V, HLSL and MSL installed"
fi

# The Python package in the prefix's folder for the system Python, importable from there alone
# (run from an empty folder, so nothing of the source or build tree is on the path), and the
# Blender add-on's zip beside the shaders.
packages=$(find "$prefix" -type d -path '*/python3*/*-packages/wrinkles' | head -n 1)
if [ -n "$packages" ]; then
  (cd "$work" && PYTHONPATH=$(dirname "$packages") /usr/bin/python3 -c '
import numpy as np, wrinkles, sys
assert wrinkles.__file__.startswith(sys.argv[1]), wrinkles.__file__
t = wrinkles.Topology(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32), np.array([[0, 1, 2]], np.uint32))
assert t.weights(np.array([[0, 0, 0], [0.5, 0, 0], [0, 1, 0]], np.float32)).tolist() == [0.5, 0.5, 0.5]
' "$prefix") || { echo "check_install: the installed Python package does not import or compute"; exit 1; }
  test -f "$(dirname "$packages")/wrinkles/__init__.pyi" || { echo "check_install: no type stubs installed"; exit 1; }
  test -f "$prefix/share/wrinkles/blender/wrinkles_blender.zip" || { echo "check_install: no Blender add-on zip installed"; exit 1; }
  echo "check_install: the Python package imports from ${packages#$prefix/} and computes; the Blender add-on is in share/wrinkles/blender"
fi
