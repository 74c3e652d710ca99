// The per-frame GPU work: deformation, the three dynamic-weight paths,
// and shading with animated and dynamic wrinkles.
//
//   geometry  the talk's pipeline: the vertex stage skins, a geometry shader computes rest and
//             skinned areas and emits three 1x1 points per triangle into an RGBA32F target with
//             additive blending (RGB = s_f * corner weight, A = corner weight) at the texel of each
//             vertex's point id; shading fetches the texel per vertex and divides.
//   compute   a per-face pass and a per-vertex gather over its group's corners in a fixed order (no
//             float atomics), the same arithmetic as the CPU core.
//   texture   the talk's appendix: per-face weights rasterised in UV space, a 13-tap Poisson-disc blur,
//             sampled per pixel at shading time (breaks at UV seams, by design).
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "wrinkles/blend.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/camera.h"
#include "wrinkles/gl/program.h"
#include "wrinkles/gl/render_target.h"
#include "wrinkles/gl/texture.h"
#include "wrinkles/normal_map.h"

namespace wr::gl {

enum class WeightPath : uint8_t {
  geometry = WR_PATH_GEOMETRY,
  compute = WR_PATH_COMPUTE,
  texture = WR_PATH_TEXTURE
};
inline constexpr NamedValue<WeightPath> kWeightPathNames[] = {{WeightPath::geometry, "geometry"},
                                                              {WeightPath::compute, "compute"},
                                                              {WeightPath::texture, "texture"}};  // names.h
constexpr std::span<const NamedValue<WeightPath>> name_table(WeightPath) { return kWeightPathNames; }

enum class View : uint8_t {
  shaded = WR_VIEW_SHADED,    // the skin-like material
  weights = WR_VIEW_WEIGHTS,  // signed influence (compress - stretch) as a diverging heat map
  masks = WR_VIEW_MASKS,      // region masks, one colour per channel
  seams = WR_VIEW_SEAMS,      // vertices that share their point with another (UV seams)
  normals = WR_VIEW_NORMALS,  // final world-space normal * 0.5 + 0.5
  influence =
      WR_VIEW_INFLUENCE,  // linear r = stretch, g = compress, b = every other map's influence summed (tests)
  color = WR_VIEW_COLOR,  // the colour layer's stored values (the bake's --color-out), or the base colour
  occlusion = WR_VIEW_OCCLUSION,  // the occlusion layer (the bake's --occlusion-out), 1 without layers
};
inline constexpr NamedValue<View> kViewNames[] = {
    {View::shaded, "shaded"}, {View::weights, "weights"},    {View::masks, "masks"},
    {View::seams, "seams"},   {View::normals, "normals"},    {View::influence, "influence"},
    {View::color, "color"},   {View::occlusion, "occlusion"}};  // names.h
constexpr std::span<const NamedValue<View>> name_table(View) { return kViewNames; }

// Zero/default-constructed means the documented default.
struct WeightSettings {
  WeightPath path = WeightPath::compute;
  float gain_stretch = 1.0f, gain_compress = 1.0f;
  uint32_t texture_size = 256;  // texture path: the UV raster's size (square)
  float blur_radius = 4.0f;     // texture path: the Poisson disc's radius in texels
  // Beyond the talk on the compute path (strain.h): `area`, `edge` or `directional` (the mesh's upload_strain;
  // directional gives two weights per vertex), iterations,
  // power and temporal smoothing (dt: seconds since the mesh's previous update; its state lives in
  // the GpuMesh, GpuMesh::reset_temporal starts over). Renderer::supports says what runs.
  StrainOptions strain = {};
  float dt = 0.0f;
  // Precision::compact (weights.h): the talk's frame on the compute path only (supports() refuses
  // it elsewhere); the CPU's compact bits.
  Precision precision = Precision::exact;
};

// What one draw shades with. Pointers are borrowed; null maps mean flat.
struct Material {
  const Texture* base = nullptr;
  const Texture* albedo_map = nullptr;  // base colour texture (multiplies `albedo`), or none
  // The material's occlusion texture (Texture::upload_data; glTF's occlusionTexture), or none: its red
  // channel darkens the ambient term, 1 + occlusion_strength * (red - 1). Occlusion layers replace it.
  const Texture* occlusion_map = nullptr;
  float occlusion_strength = 1.0f;
  bool occlusion_on_color_uv = true;  // it reads the base colour's UV set (else the maps' set)
  // The K wrinkle maps: an array texture (Texture::upload_normal_maps), layer k = map k; null = all flat.
  const Texture* maps = nullptr;
  uint32_t map_count =
      2;  // the influences computed (<= WR_MAX_MAPS); maps past the texture's layers are flat
  uint32_t stretch_map = 0, compress_map = 1;  // the maps the dynamic weight drives (WR_MAX_MAPS: none)
  // The directional measure (two weights per vertex): the maps of compression along u and v and
  // stretch along u and v; WR_MAX_MAPS (default) falls back to compress_map / stretch_map.
  uint32_t compress_u_map = WR_MAX_MAPS, compress_v_map = WR_MAX_MAPS, stretch_u_map = WR_MAX_MAPS,
           stretch_v_map = WR_MAX_MAPS;
  // Region masks: an array texture (Texture::upload_masks), layer m = regions 4m .. 4m + 3.
  const Texture* masks = nullptr;
  uint32_t mask_count = 0;  // mask layers used (<= WR_MAX_MASKS; 0: no animated wrinkles)
  // a_{r, k}: map k's weight of region r (mask r / 4, channel r % 4) at [k * WR_MAX_REGIONS + r].
  std::array<float, WR_MAX_MAPS * WR_MAX_REGIONS> map_weights{};
  // Colour and occlusion layers (Texture::upload_layers: layer 0 the base, 1 + k map k's variant),
  // blended with the influences: value = base + sum_k i_k (V_k - base), clamped. Bit k of the variant
  // masks says map k has one. The colour layers replace albedo_map (`albedo` still multiplies); the
  // occlusion layer darkens the ambient term.
  const Texture* color_layers = nullptr;
  const Texture* occlusion_layers = nullptr;
  uint32_t color_variants = 0, occlusion_variants = 0;
  bool layers = true;  // shade the colour and occlusion layers (when given)
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  float normal_scale = 1.0f;
  // Texture transforms (KHR_texture_transform, uv' = M * (u, v, 1)): the base normal map's; the base
  // colour texture's (applied to the vertex's colour UV set); the wrinkle maps', masks' and layers';
  // the occlusion texture's.
  float base_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
  float albedo_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
  float map_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
  float occlusion_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};  // the occlusion texture's
  bool animated = true;                               // the masked, artist-driven wrinkles
  bool dynamic = true;                                // the geometric wrinkles of the last update_weights
  float albedo[3] = {0.80f, 0.52f, 0.42f};            // skin-like defaults
  float roughness = 0.45f;

  // Sets map k's weight of region r (a_{r,k}); the talk's signed slider s is
  // set_weight(r, stretch_map, max(-s, 0)) and set_weight(r, compress_map, max(s, 0)).
  void set_weight(size_t region, size_t map, float a) { map_weights[map * WR_MAX_REGIONS + region] = a; }
  void set_signed_weight(size_t region, float s) {
    if (stretch_map < WR_MAX_MAPS) set_weight(region, stretch_map, std::max(-s, 0.0f));
    if (compress_map < WR_MAX_MAPS) set_weight(region, compress_map, std::max(s, 0.0f));
  }
};

struct DrawDesc {
  View view = View::shaded;
  Camera camera;
  Mat4 model = kIdentity4;  // the instance's world transform for display
  float exposure = 1.0f;
  float light_direction[3] = {-0.45f, 0.6f, 0.66f};  // towards the key light (normalised by the shader)
  float light_intensity = 3.2f;
  float clear_color[3] = {0.055f, 0.06f, 0.07f};
  bool clear = true;  // clear colour and depth first (false: draw over what is there, e.g. another part)
};

// GPU time of the stages of the last update_weights / draw, when timing is on: GL_TIME_ELAPSED queries
// on a GPU; on a CPU renderer (llvmpipe, whose timer queries miss compute dispatches) the wall time
// between two glFinish calls around the stage.
struct Timings {
  double deform_ms = 0, weights_ms = 0, shading_ms = 0;
};

// Where the renderer's binding points and texture units start in the host's context, chosen at run
// time (default: from 0). The renderer takes kStorageBindings storage-buffer binding points from
// first_storage_binding, kUniformBindings uniform-buffer ones from first_uniform_binding, and
// kTextureUnits texture units from first_texture_unit (the numbers of wrinkles_gpu.h are offsets
// into these ranges); init() checks each range against the context's GL_MAX_* limits.
struct RendererOptions {
  static constexpr uint32_t kStorageBindings = WR_SSBO_CORNER_WEIGHTS16 + 1;
  static constexpr uint32_t kUniformBindings = WR_UBO_BLUR + 1;
  static constexpr uint32_t kTextureUnits = WR_TEX_ALBEDO + 1;
  uint32_t first_storage_binding = 0;
  uint32_t first_uniform_binding = 0;
  uint32_t first_texture_unit = 0;
};

class Renderer {
 public:
  Renderer() = default;
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Builds every program with its bindings moved to `options`' ranges; ok, or Result::gpu_error with
  // the first compile/link error ("FILE:LINE: ...") or the limit a range exceeds ("the renderer
  // needs GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS >= 32, this context has 16").
  Status init(const RendererOptions& options = {});
  const RendererOptions& options() const { return options_; }
  // Ok when update_weights runs `settings` as asked on `mesh`, else Result::unsupported and why: the
  // beyond-the-talk options run on the compute path only, `edge` and `directional` need the mesh's upload_strain.
  static Status supports(const GpuMesh& mesh, const WeightSettings& settings);
  // Deforms the mesh at its current pose and runs `settings.path`: after this, draw() shades with
  // these weights and read_vertex_weights() reads them. Settings it does not support (supports()) are
  // refused with its Result::unsupported and reason, and nothing runs: never a silent fallback.
  Status update_weights(GpuMesh& mesh, const WeightSettings& settings);
  // The finished per-vertex weights s_v of the last update, in vertex order (for the texture path:
  // the blurred raster sampled at each vertex's UV); for the directional measure (s_u, s_v) per
  // vertex, interleaved.
  void read_vertex_weights(GpuMesh& mesh, std::vector<float>& out);
  // The per-face weights s_f of the last update (compute and texture paths, and `none` smoothing).
  void read_face_weights(GpuMesh& mesh, std::vector<float>& out);
  // Shades the mesh into `target` (cleared first unless desc.clear is false).
  void draw(GpuMesh& mesh, const Material& material, const DrawDesc& desc, RenderTarget& target);

  void set_timing(bool on) { timing_ = on; }
  const Timings& timings() const { return timings_; }
  const char* timing_method() const { return wall_clock_timing_ ? "glFinish wall clock" : "GL_TIME_ELAPSED"; }

 private:
  void bind_mesh(GpuMesh& mesh);
  void ensure_texture_targets(GpuMesh& mesh, uint32_t size);
  void begin_timer();
  double end_timer();
  void run_strain(GpuMesh& mesh, const WeightSettings& settings);
  void run_texture_path(GpuMesh& mesh, const WeightSettings& settings);
  static void set_params(GpuMesh& mesh, const WeightSettings& settings, bool strain);
  void bind_material(const Material& material, FrameParams& frame);
  // The host's binding point or texture unit of a wrinkles_gpu.h number.
  unsigned ssbo(unsigned slot) const { return options_.first_storage_binding + slot; }
  unsigned ubo(unsigned slot) const { return options_.first_uniform_binding + slot; }
  unsigned unit(unsigned slot) const { return options_.first_texture_unit + slot; }
  RendererOptions options_;
  Program deform_, face_weights_, gather_, face_weights_compact_, gather_compact_, accumulate_, readback_,
      uv_raster_, blur_, shade_;
  Program strain_edge_, strain_faces_, strain_gather_, strain_finish_, strain_directional_,
      strain_directional_gather_;
  Texture flat_, flat_maps_, zero_masks_, white_layers_;
  unsigned empty_vao_ = 0, query_ = 0, frame_buffer_ = 0, blur_buffer_ = 0;
  float taps_[26] = {};
  bool timing_ = false, wall_clock_timing_ = false;
  std::chrono::steady_clock::time_point timer_start_;
  Timings timings_;
};

}  // namespace wr::gl
