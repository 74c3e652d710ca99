#!/usr/bin/env bash
# Makes the compressed and quantized copies of Blender's sleeve with the real tools: gltfpack 0.18
# (Debian's gltfpack) and draco_transcoder (Debian's draco 1.5.5, the Draco library's own glTF
# transcoder; Debian's Blender 3.4 has no Draco library, so its exporter cannot write Draco).
# scripts/install-deps.sh installs both. The tests load the files (tests/io/gltf_extensions_test.cpp).
#   sleeve_quantized.glb   KHR_mesh_quantization (gltfpack's default: 16-bit positions, 8-bit normals)
#   sleeve_meshopt.glb     the same, then EXT_meshopt_compression (-c): decodes to the same bytes
#   sleeve_meshopt_cc.gltf (+ .bin) -cc: higher compression, lossy filters on normals and animation
#   sleeve_meshopt_cf.glb  -cf: compressed, with an uncompressed fallback buffer
#   sleeve_draco.glb       KHR_draco_mesh_compression at draco_transcoder's defaults (11-bit positions)
#   character_draco.glb    Blender's character without its shape key (assets/blender/character_no_morphs.glb)
#   character_meshopt.glb  Blender's character (assets/blender/character.glb) through gltfpack -c -noq: without
#                          -noq gltfpack quantises every mesh on one grid, and the badge's centimetre
#                          coordinates stretch it to 8 mm steps on the metre-scale skinned parts
#   character_quantized.glb Blender's character through gltfpack's defaults: quantized UVs read through
#                          KHR_texture_transform on its base colour and normal textures
# -kn -ke keep the node names and extras. gltfpack drops the texture coordinates (no material uses them).
set -euo pipefail
cd "$(dirname "$0")"
src=../blender/sleeve.glb
gltfpack -kn -ke -i "$src" -o sleeve_quantized.glb
gltfpack -kn -ke -c -i "$src" -o sleeve_meshopt.glb
gltfpack -kn -ke -cc -i "$src" -o sleeve_meshopt_cc.gltf
gltfpack -kn -ke -cf -i "$src" -o sleeve_meshopt_cf.glb
draco_transcoder -i "$src" -o sleeve_draco.glb
if [ -f ../blender/character.glb ]; then
  draco_transcoder -i ../blender/character_no_morphs.glb -o character_draco.glb  # no morph targets in draco 1.5
  gltfpack -kn -ke -c -noq -i ../blender/character.glb -o character_meshopt.glb  # float positions (see above)
  gltfpack -kn -ke -i ../blender/character.glb -o character_quantized.glb
fi
