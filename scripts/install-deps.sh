#!/usr/bin/env bash
# Installs what wrinkles needs to build and test, from Debian 12's own packages.
# Runs as root (CI) or through sudo.
set -euo pipefail

packages=(
  cmake make g++            # the toolchain (CMake 3.25, GCC 12)
  libmeshoptimizer-dev      # the exact position weld (meshopt_generateVertexRemap)
  libgtest-dev googletest   # GoogleTest, through CTest
  libbenchmark-dev          # Google Benchmark: wrinkles_bench
  libpng-dev                # PNG in and out, 8 and 16 bits
  glslang-tools             # glslangValidator: the shaders compile for OpenGL and Vulkan
  spirv-tools spirv-cross   # spirv-val checks the Vulkan shaders; spirv-cross makes the HLSL / MSL library
  clang libclang-rt-14-dev  # libFuzzer for the fuzz targets in fuzz/
  clang-format  # the code's format (.clang-format), checked first by scripts/test.sh
  libtinygltf-dev           # glTF 2.0 parsing (the importer validates on top of it)
  libdraco-dev              # KHR_draco_mesh_compression (Blender's exporter writes it)
  gltfpack draco            # assets/compressed/make_assets.sh: gltfpack and draco_transcoder (test files)
  nlohmann-json3-dev        # JSON: wrinkles inspect --json, test files
  libglm-dev                # GLM: node transforms (io) and camera matrices (gl)
  libcli11-dev              # CLI11: one command-line parser for every subcommand (tools/cli.h)
  assimp-testmodels         # real, partly malformed glTF files the tests load
  pkg-config                # finds epoxy
  libepoxy-dev              # OpenGL / EGL function loading for src/gl
  libegl-dev libegl-mesa0   # EGL (glvnd) and Mesa's EGL driver: headless contexts
  libgl1-mesa-dri           # Mesa's drivers, llvmpipe among them: GL 4.5 on the CPU for the tests
  libglfw3-dev libglx-mesa0 # windows with a GL 4.5 context (the viewer), GLX through Mesa
  libimgui-dev              # Dear ImGui: the viewer's panel (and its GLFW / OpenGL 3 backend sources)
  xvfb xauth                # a virtual X display for the window tests (xvfb-run)
  libstb-dev                # stb_truetype: the demo's contact-sheet labels
  fonts-dejavu-core         # the labels' font (DejaVu Sans)
  ffmpeg                    # the demo's MP4s (optional at run time: without it, PNG frames only)
  python3-dev pybind11-dev  # the Python module `wrinkles` (for the system python3, which Blender runs too)
  python3-numpy python3-pytest  # its arrays, and its tests
  python3-pip python3-setuptools python3-wheel python3-venv  # `pip install --no-build-isolation .` (pyproject.toml, setup.py), offline
  blender                   # Blender 3.4: the add-on's host and its headless test (and the exporter of assets/blender)
  libvulkan-dev             # the Vulkan backend (wrinkles::vk) and examples/vulkan
  mesa-vulkan-drivers vulkan-validationlayers  # lavapipe (Vulkan on the CPU) and the Khronos validation layer, for its tests
  crossbuild-essential-arm64 qemu-user  # the core cross-built for aarch64 and its tests run under qemu
  libmeshoptimizer-dev:arm64 libgtest-dev:arm64
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# The :arm64 packages come from Debian's arm64 archive (multiarch).
if ! dpkg --print-foreign-architectures | grep -qx arm64; then $sudo dpkg --add-architecture arm64; fi
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
