#version 450
// Step 3: a 13-tap Poisson-disc blur (the centre and 12 well-spread points of the unit disc, chosen
// by src/gl/renderer.cpp), on (weighted sum, coverage) so that the later division normalises.
#include "wrinkles_gpu.h"
layout(location = 0) in vec2 uv;
layout(WR_SET_TEX binding = WR_TEX_SOURCE) uniform sampler2D source;
layout(std140, WR_SET_UBO binding = WR_UBO_BLUR) uniform BlurParams {
  vec4 taps[13];  // .xy: offsets in texels (gpu_types.h, BlurParams)
  float radius;   // texels
} blur;
layout(location = 0) out vec2 blurred;
void main() {
  vec2 texel = 1.0 / vec2(textureSize(source, 0));
  vec2 sum = vec2(0.0);
  for (int i = 0; i < 13; ++i) sum += texture(source, uv + blur.taps[i].xy * blur.radius * texel).rg;
  blurred = sum / 13.0;
}
