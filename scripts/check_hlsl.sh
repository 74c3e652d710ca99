#!/usr/bin/env bash
# The shipped HLSL of the compute pipeline, checked without D3D, as the test suite runs it:
#   bash scripts/check_hlsl.sh BUILD/shaders WORK_DIR WRINKLES_EXECUTABLE SHADER_COUNT
# Each share/wrinkles/shaders/hlsl/*.comp.hlsl compiles with glslang's HLSL front end
# (glslangValidator -D -V), passes spirv-val, and the SPIR-V it gives runs the Vulkan backend
# (`wrinkles weights --device vulkan` with WRINKLES_VULKAN_SHADERS, the validation layer on): its CSV
# is the built-in SPIR-V's, byte for byte, for the talk's frame (exact and compact) and every option beyond it, and the
# CPU's for the options whose shaders use no pow or exp. The mesh is deformed on the GPU, by the HLSL's
# deform.comp in double and, in one run, its deform_float.comp (WRINKLES_VULKAN_DEFORM=float). Each MSL
# file (all but the double deformation: Metal has no double) exists and declares its kernel.
set -euo pipefail
shaders=$1
work=$2
cli=$3
expected=$4  # the build's count of compute shaders (cmake/shaders.cmake)
source_dir=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"
count=0
msls=0
for f in "$shaders"/hlsl/*.comp.hlsl; do
  name=$(basename "$f" .hlsl)
  glslangValidator -D -V -S comp -e main --target-env vulkan1.1 "$f" -o "$work/$name.spv" > "$work/$name.log" || {
    cat "$work/$name.log"; echo "check_hlsl: $name.hlsl does not compile with glslang's HLSL front end"; exit 1; }
  spirv-val --target-env vulkan1.1 "$work/$name.spv" || { echo "check_hlsl: $name.hlsl: spirv-val refuses its SPIR-V"; exit 1; }
  msl="$shaders/msl/$name.metal"
  # Metal has no double: the deformation ships as MSL in its float variant only.
  if [ "$name" != deform.comp ]; then
    grep -q "kernel void main0" "$msl" || { echo "check_hlsl: $msl lacks its kernel"; exit 1; }
    msls=$((msls + 1))
  fi
  count=$((count + 1))
done
[ "$count" -eq "$expected" ] || { echo "check_hlsl: expected the $expected compute shaders in $shaders/hlsl, found $count"; exit 1; }
export WRINKLES_VULKAN_VALIDATION=1
runs=0
while read -r deform file time exact options; do
  [ -n "$file" ] || continue
  export WRINKLES_VULKAN_DEFORM=$deform  # "float": the deformation's float variant
  # shellcheck disable=SC2086
  WRINKLES_VULKAN_SHADERS="$work" "$cli" weights "$source_dir/assets/blender/$file" --time "$time" $options --device vulkan --out "$work/hlsl.csv"
  # shellcheck disable=SC2086
  "$cli" weights "$source_dir/assets/blender/$file" --time "$time" $options --device vulkan --out "$work/glsl.csv"
  cmp -s "$work/hlsl.csv" "$work/glsl.csv" || { echo "check_hlsl: $file $options: the HLSL-built pipeline differs from the built-in one"; exit 1; }
  if [ "$exact" = cpu ]; then
    # shellcheck disable=SC2086
    "$cli" weights "$source_dir/assets/blender/$file" --time "$time" $options --out "$work/cpu.csv"
    cmp -s "$work/hlsl.csv" "$work/cpu.csv" || { echo "check_hlsl: $file $options: the HLSL-built pipeline differs from the CPU"; exit 1; }
  fi
  runs=$((runs + 1))
done <<'CASES'
best character.glb 1.04 cpu
best sleeve.glb 1.0 cpu --smoothing uniform
best squash.glb 1.0 cpu --smoothing none
best sleeve.glb 1.0 cpu --measure edge --iterations 2
best character.glb 1.04 cpu --precision compact
best character.glb 0.6 cpu --measure directional --iterations 1
best sleeve.glb 0.6 gpu --power 2 --temporal-attack 0.1 --temporal-release 0.3
float character.glb 1.04 gpu
CASES
echo "check_hlsl: $count HLSL compute shaders compile with glslang and pass spirv-val; their SPIR-V on Vulkan (deforming on the GPU, in double and in float) gave the built-in pipeline's weights in $runs runs (the CPU's in $((runs - 2))); $msls MSL kernels"
