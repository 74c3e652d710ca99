// Constants shared by C++ (include/wrinkles/blend.h) and GLSL (shaders/wrinkles.glsl): one place, so
// the two cannot drift. Plain #defines, valid in both languages.
#ifndef WRINKLES_SHARED_H
#define WRINKLES_SHARED_H

// Blend modes (SPEC.md section 2): n = blend(base, wrinkle)
#define WR_BLEND_WHITEOUT 0
#define WR_BLEND_RNM 1
#define WR_BLEND_UDN 2
#define WR_BLEND_PARTIAL_DERIVATIVE 3
#define WR_BLEND_LINEAR 4

// Wrinkle map roles in the talk's two-map rig
#define WR_MAP_STRETCH 0
#define WR_MAP_COMPRESS 1

#endif
