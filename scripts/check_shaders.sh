#!/usr/bin/env bash
# Checks the shaders the build exports for other APIs (cmake/shaders.cmake), as the test suite runs it:
#   bash scripts/check_shaders.sh BUILD/shaders WORK_DIR COUNT
# COUNT is how many pipeline shaders the build exports (cmake/shaders.cmake's list, which the test
# passes): vulkan/ must hold exactly those.
# Each self-contained pipeline shader in vulkan/ compiles with glslangValidator -V, passes spirv-val
# and converts to HLSL with spirv-cross (the deforming ones also with -DWR_DEFORM_FLOAT, which must need
# no Float64); the translated function library exists and names every
# wr_ function of shaders/wrinkles.glsl. The geometry shader is compiled and validated but not
# converted: spirv-cross has no HLSL geometry-shader output (the talk's D3D10 stage; engines use the
# compute path there).
set -euo pipefail
shaders=$1
work=$2
expected=$3
mkdir -p "$work"
count=0
floats=0
for f in "$shaders"/vulkan/*; do
  name=$(basename "$f")
  glslangValidator -V --target-env vulkan1.1 "$f" -o "$work/$name.spv" > "$work/$name.log" || {
    cat "$work/$name.log"; echo "check_shaders: $name does not compile for Vulkan"; exit 1; }
  spirv-val --target-env vulkan1.1 "$work/$name.spv" || { echo "check_shaders: $name: spirv-val refuses it"; exit 1; }
  if [[ $name != *.geom ]]; then
    spirv-cross --hlsl --shader-model 50 "$work/$name.spv" --output "$work/$name.hlsl" ||
      { echo "check_shaders: $name: spirv-cross --hlsl fails"; exit 1; }
  fi
  # The deformation's float variant, for hosts without 64-bit floats: no Float64 capability at all.
  if grep -q WR_DEFORM_FLOAT "$f"; then
    glslangValidator -V --target-env vulkan1.1 -DWR_DEFORM_FLOAT "$f" -o "$work/$name.float.spv" > "$work/$name.float.log" || {
      cat "$work/$name.float.log"; echo "check_shaders: $name with WR_DEFORM_FLOAT does not compile"; exit 1; }
    spirv-val --target-env vulkan1.1 "$work/$name.float.spv" || { echo "check_shaders: $name with WR_DEFORM_FLOAT: spirv-val refuses it"; exit 1; }
    if spirv-dis "$work/$name.float.spv" | grep -q "Capability Float64"; then
      echo "check_shaders: $name with WR_DEFORM_FLOAT still needs Float64"; exit 1
    fi
    floats=$((floats + 1))
  fi
  count=$((count + 1))
done
[ "$floats" -ge 2 ] || { echo "check_shaders: expected the deforming shaders (deform.comp, accumulate.vert...) to have the WR_DEFORM_FLOAT variant, found $floats"; exit 1; }
[ "$count" -eq "$expected" ] || { echo "check_shaders: the build exports $expected pipeline shaders, $shaders/vulkan holds $count"; exit 1; }
source_dir=$(cd "$(dirname "$0")/.." && pwd)
for fn in $(grep -o '^[a-z0-9]* wr_[a-z0-9_]*(' "$source_dir/shaders/wrinkles.glsl" | sed 's/.* \(wr_[a-z0-9_]*\)(/\1/' | sort -u); do
  for lib in "$shaders/hlsl/wrinkles.hlsl" "$shaders/msl/wrinkles.metal"; do
    grep -q "\b$fn(" "$lib" || { echo "check_shaders: $lib lacks $fn"; exit 1; }
  done
done
echo "check_shaders: $count pipeline shaders compile for Vulkan and pass spirv-val ($((count - 1)) converted to HLSL, $floats also without Float64); the HLSL and MSL library is complete"
