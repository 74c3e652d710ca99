#version 450
// Step 3: a 13-tap Poisson-disc blur (the centre and 12 well-spread points of the unit disc, chosen
// by src/gl/renderer.cpp), on (weighted sum, coverage) so that the later division normalises.
#include "wrinkles_gpu.h"
in vec2 uv;
layout(binding = WR_TEX_SOURCE) uniform sampler2D source;
uniform vec2 taps[13];   // offsets in texels
uniform float radius;    // texels
layout(location = 0) out vec2 blurred;
void main() {
  vec2 texel = 1.0 / vec2(textureSize(source, 0));
  vec2 sum = vec2(0.0);
  for (int i = 0; i < 13; ++i) sum += texture(source, uv + taps[i] * radius * texel).rg;
  blurred = sum / 13.0;
}
