// Constants shared by C++ (include/wrinkles/blend.h) and GLSL (shaders/wrinkles.glsl): one place, so
// the two cannot drift. Plain #defines, valid in both languages.
#ifndef WRINKLES_SHARED_H
#define WRINKLES_SHARED_H
// One #define a line, as GLSL and the docs' table test read them:
// clang-format off

// Blend modes: n = blend(base, wrinkle)
#define WR_BLEND_WHITEOUT 0
#define WR_BLEND_RNM 1
#define WR_BLEND_UDN 2
#define WR_BLEND_PARTIAL_DERIVATIVE 3
#define WR_BLEND_LINEAR 4

// Wrinkle map roles in the talk's two-map rig
#define WR_MAP_STRETCH 0
#define WR_MAP_COMPRESS 1

// The weights heat map (the sign convention: blue stretch at -1, white 0, red compress at +1):
// ColorBrewer's RdBu, 11 classes (Cynthia Brewer, colorbrewer2.org), a diverging scheme designed for
// display; values are sRGB-encoded, interpolated linearly between entries, entry k at s = k / 5 - 1.
#define WR_DIVERGING_COUNT 11
#define WR_DIVERGING_0 0.0196, 0.1882, 0.3804  /* #053061 */
#define WR_DIVERGING_1 0.1294, 0.4000, 0.6745  /* #2166ac */
#define WR_DIVERGING_2 0.2627, 0.5765, 0.7647  /* #4393c3 */
#define WR_DIVERGING_3 0.5725, 0.7725, 0.8706  /* #92c5de */
#define WR_DIVERGING_4 0.8196, 0.8980, 0.9412  /* #d1e5f0 */
#define WR_DIVERGING_5 0.9686, 0.9686, 0.9686  /* #f7f7f7 */
#define WR_DIVERGING_6 0.9922, 0.8588, 0.7804  /* #fddbc7 */
#define WR_DIVERGING_7 0.9569, 0.6471, 0.5098  /* #f4a582 */
#define WR_DIVERGING_8 0.8392, 0.3765, 0.3020  /* #d6604d */
#define WR_DIVERGING_9 0.6980, 0.0941, 0.1686  /* #b2182b */
#define WR_DIVERGING_10 0.4039, 0.0000, 0.1216  /* #67001f */

// clang-format on
#endif
