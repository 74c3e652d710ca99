#!/usr/bin/env bash
# Makes the compressed and quantized copies of Blender's sleeve with gltfpack (Debian's gltfpack
# 0.18, which scripts/install-deps.sh installs). The tests load them (tests/io/gltf_extensions_test.cpp).
#   sleeve_quantized.glb   KHR_mesh_quantization (gltfpack's default: 16-bit positions, 8-bit normals)
#   sleeve_meshopt.glb     the same, then EXT_meshopt_compression (-c): decodes to the same bytes
#   sleeve_meshopt_cc.gltf (+ .bin) -cc: higher compression, lossy filters on normals and animation
#   sleeve_meshopt_cf.glb  -cf: compressed, with an uncompressed fallback buffer
# -kn -ke keep the node names and extras. gltfpack drops the texture coordinates (no material uses them).
set -euo pipefail
cd "$(dirname "$0")"
src=../blender/sleeve.glb
gltfpack -kn -ke -i "$src" -o sleeve_quantized.glb
gltfpack -kn -ke -c -i "$src" -o sleeve_meshopt.glb
gltfpack -kn -ke -cc -i "$src" -o sleeve_meshopt_cc.gltf
gltfpack -kn -ke -cf -i "$src" -o sleeve_meshopt_cf.glb
