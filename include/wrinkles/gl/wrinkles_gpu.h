// Binding points and layout constants of the GPU pipeline (src/gl, shaders/gl), shared by C++ and GLSL
// Plain #defines, valid in both languages. The std140/std430 blocks themselves are
// written twice, in shaders/gl/common.glsl and include/wrinkles/gl/gpu_types.h; a test
// (tests/gl/program_test.cpp) asks the GL for the members' offsets and compares them with offsetof.
#ifndef WRINKLES_GPU_H
#define WRINKLES_GPU_H
// One #define a line, as GLSL and the docs' table test read them:
// clang-format off

// Shader storage buffers
#define WR_SSBO_VERTICES 0        // VertexIn per vertex (rest data, skin, group)
#define WR_SSBO_MORPH_DELTAS 1    // float3 per vertex per morph target, target-major
#define WR_SSBO_JOINT_MATRICES 2  // mat4 per joint (world * inverse bind)
#define WR_SSBO_MORPH_WEIGHTS 3   // float per morph target
#define WR_SSBO_DEFORMED 4        // DeformedVertex per vertex
#define WR_SSBO_INDICES 5         // uint, 3 per face
#define WR_SSBO_FACE_REST 6       // vec2 per face: rest twice area, its inverse (0 = degenerate)
#define WR_SSBO_FACE_WEIGHTS 7    // vec2 per face: s_f, 1 if the face contributes this frame else 0
#define WR_SSBO_GROUP_OFFSETS 8   // uint per group + 1: CSR offsets into group corners
#define WR_SSBO_GROUP_CORNERS 9   // uint per corner: corners 3f + c of each group, ascending
#define WR_SSBO_CORNER_WEIGHTS 10 // float per corner: normalised corner weight (topology.h)
#define WR_SSBO_VERTEX_WEIGHTS 11 // float per vertex: the finished weight s_v
#define WR_SSBO_TEST_IN 12        // tests only
#define WR_SSBO_TEST_OUT 13
// Beyond the talk (strain.h) on the compute path
#define WR_SSBO_POINTS_IN 14      // vec2 per vertex: point weights before the response (read; y: s_v)
#define WR_SSBO_POINTS_OUT 15     // vec2 per vertex: the same (written); the passes ping-pong
#define WR_SSBO_STRAIN_FACES 16   // vec4 per face: (value, value v, contributes, 0): t_f, or directional s_f
#define WR_SSBO_TEMPORAL 17       // vec2 per vertex: temporal smoothing's y
#define WR_SSBO_EDGE_GROUPS 18    // uint per vertex: its welded group (edge measure)
#define WR_SSBO_EDGE_REPS 19      // uint per group: its representative vertex
#define WR_SSBO_EDGE_OFFSETS 20   // uint per group + 1: CSR into the edges
#define WR_SSBO_EDGES 21          // vec2 per edge: (the other group as uint bits, rest length)
#define WR_SSBO_FACE_UV 22        // 2 vec4 per face: the directional measure's (a, b, c, d), (1/|T|, 1/|B|, 0, 0)
#define WR_SSBO_VERTEX_WEIGHTS_V 23  // float per vertex: the directional measure's s_v (s_u in VERTEX_WEIGHTS)
#define WR_SSBO_GATHER_CORNERS 24 // uint per corner: the plain gather's order (by CPU block), WR_GATHER_END ends a block's run
#define WR_GATHER_END 0x80000000u
// Precision::compact on the compute path (weights.h): face_weights_compact.comp and
// gather_weights_compact.comp read these in place of WR_SSBO_FACE_REST and WR_SSBO_CORNER_WEIGHTS
#define WR_SSBO_FACE_INVERSE 25   // float per face: the compact 1 / rest twice area (0 = contributes nothing)
#define WR_SSBO_CORNER_WEIGHTS16 26  // uint per 2 corners: compact corner weights q, corner k in bits 16 (k & 1) and up
#define WR_COMPACT_WEIGHT_SCALE 0x37800080u  // the bits of 1.0f / 65535.0f: a weight is q times this

// Uniform blocks
#define WR_UBO_MESH 0             // MeshParams
#define WR_UBO_FRAME 1            // FrameParams (shading)
#define WR_UBO_BLUR 2             // BlurParams (the texture path's blur)

// Texture units
#define WR_TEX_BASE 0             // base normal map
#define WR_TEX_MAPS 1             // wrinkle maps: a 2D array texture, layer k = map k
#define WR_TEX_MASKS 2            // region masks: a 2D array texture, layer m = regions 4m .. 4m + 3
#define WR_TEX_COLOR_LAYERS 3     // colour layers: array, layer 0 = the base colour, 1 + k = map k's variant
#define WR_TEX_OCCLUSION_LAYERS 4 // occlusion layers: the same layout
#define WR_TEX_OCCLUSION 5        // the material's occlusion texture (linear; red channel)
#define WR_TEX_ACCUMULATION 7     // the geometry path's per-point sums (RGBA32F)
#define WR_TEX_SMOOTHED 8         // the texture path's blurred per-face weights (RG32F)
#define WR_TEX_SOURCE 9           // the texture path's raster, read by the blur
#define WR_TEX_ALBEDO 10          // base colour (sRGB texture: sampled linear)

#define WR_MAX_MAPS 8             // wrinkle maps shaded (K)
#define WR_MAX_MASKS 10           // mask textures shaded
#define WR_MAX_REGIONS 40         // 4 per mask

// FrameParams::flags (shading)
#define WR_FLAG_ANIMATED 1u      // masked, artist-driven wrinkles on
#define WR_FLAG_DYNAMIC 2u       // geometric wrinkles on
#define WR_FLAG_DIRECTX 4u       // maps use DirectX green (-Y)
#define WR_FLAG_BASE_XY 8u       // two-channel base map (z rebuilt)
#define WR_FLAG_ALBEDO_MAP 64u   // the base colour texture multiplies FrameParams::albedo
#define WR_FLAG_COLOR_LAYERS 128u     // the colour layers replace the base colour texture
#define WR_FLAG_OCCLUSION_LAYERS 256u // the occlusion layers darken the ambient term
#define WR_FLAG_OCCLUSION_MAP 512u    // the material's occlusion texture darkens it (the layers replace it)
#define WR_FLAG_OCCLUSION_COLOR_UV 1024u // that texture reads the colour UV set (else the maps' set)

// Compute work-group size (1D)
#define WR_GROUP_SIZE 64

// Smoothing modes as the shaders see them (wr::Smoothing's order)
#define WR_SMOOTH_ANGLE 0
#define WR_SMOOTH_UNIFORM 1
#define WR_SMOOTH_NONE 2
#define WR_SMOOTH_VERTEX_INDEX 3

// Strain measures (wr::Measure's order)
#define WR_MEASURE_AREA 0
#define WR_MEASURE_EDGE 1
#define WR_MEASURE_DIRECTIONAL 2

// Weight paths (wr::gl::WeightPath's order)
#define WR_PATH_GEOMETRY 0
#define WR_PATH_COMPUTE 1
#define WR_PATH_TEXTURE 2

// Debug views (wr::gl::View's order)
#define WR_VIEW_SHADED 0
#define WR_VIEW_WEIGHTS 1
#define WR_VIEW_MASKS 2
#define WR_VIEW_SEAMS 3
#define WR_VIEW_NORMALS 4
#define WR_VIEW_INFLUENCE 5
#define WR_VIEW_COLOR 6
#define WR_VIEW_OCCLUSION 7

// GLSL only: the binding model. For OpenGL the binding numbers above are the GL's binding points and
// texture units; for Vulkan (glslangValidator -V defines VULKAN) each kind gets its own descriptor
// set, so the numbers never collide: set 0 storage buffers, set 1 uniform buffers, set 2 textures.
#ifndef __cplusplus
#ifdef VULKAN
#define WR_SET_SSBO set = 0,
#define WR_SET_UBO set = 1,
#define WR_SET_TEX set = 2,
#define WR_VERTEX_ID gl_VertexIndex
#else
#define WR_SET_SSBO
#define WR_SET_UBO
#define WR_SET_TEX
#define WR_VERTEX_ID gl_VertexID
#endif
#endif

// clang-format on
#endif
