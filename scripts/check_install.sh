#!/usr/bin/env bash
# The installed package as an engine sees it (SPEC.md section 8), as CI runs it:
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

cmake -S "$source_dir/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer.log"
cmake --build "$work/consumer" > "$work/consumer-build.log"
"$work/consumer/consumer"

PKG_CONFIG_PATH="$prefix/lib/pkgconfig" g++ "$source_dir/examples/consumer/main.cpp" -o "$work/pc_consumer" \
  $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs wrinkles)
"$work/pc_consumer" > /dev/null
echo "check_install: the consumer builds and runs through find_package and through pkg-config"

if [ -f "$prefix/lib/libwrinkles_gl.a" ]; then
  mkdir -p "$work/gl_consumer"
  cat > "$work/gl_consumer/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(gl_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(wrinkles REQUIRED COMPONENTS core io gl)
add_executable(gl_consumer main.cpp)
target_link_libraries(gl_consumer PRIVATE wrinkles::gl)
CMAKE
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
  echo "check_install: a program links wrinkles::io and wrinkles::gl from the package"
fi
