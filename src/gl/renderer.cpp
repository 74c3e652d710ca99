#include "wrinkles/gl/renderer.h"

#include <epoxy/gl.h>

#include "blur_taps.h"
#include "state_guard.h"

#include <numbers>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace wr::gl {

// ---- renderer -----------------------------------------------------------------------------------

namespace {

GLuint groups(size_t n) { return GLuint((n + WR_GROUP_SIZE - 1) / WR_GROUP_SIZE); }

}  // namespace

Renderer::~Renderer() {
  if (empty_vao_) glDeleteVertexArrays(1, &empty_vao_);
  if (query_) glDeleteQueries(1, &query_);
  if (frame_buffer_) glDeleteBuffers(1, &frame_buffer_);
  if (blur_buffer_) glDeleteBuffers(1, &blur_buffer_);
}

namespace {

// The renderer's binding ranges against this context's limits: GL 4.5 guarantees only 8
// storage-buffer binding points, the renderer uses 24.
Status check_limits(const RendererOptions& o) {
  struct Limit {
    GLenum name;
    const char* text;
    uint64_t needed;
  };
  const Limit limits[] = {
      {GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, "GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS",
       uint64_t(o.first_storage_binding) + RendererOptions::kStorageBindings},
      {GL_MAX_UNIFORM_BUFFER_BINDINGS, "GL_MAX_UNIFORM_BUFFER_BINDINGS",
       uint64_t(o.first_uniform_binding) + RendererOptions::kUniformBindings},
      {GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, "GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS",
       uint64_t(o.first_texture_unit) + RendererOptions::kTextureUnits},
  };
  for (const Limit& l : limits) {
    GLint value = 0;
    glGetIntegerv(l.name, &value);
    if (uint64_t(value) < l.needed)
      return Status::failure(Result::gpu_error, std::string("the renderer needs ") + l.text +
                                                    " >= " + std::to_string(l.needed) +
                                                    ", this context has " + std::to_string(value));
  }
  return {};
}

// Moves every storage block, uniform block and sampler of `program` from its wrinkles_gpu.h number
// (the shaders' `binding =`) to the host's range: glShaderStorageBlockBinding, glUniformBlockBinding
// and the samplers' unit uniforms.
void move_bindings(GLuint program, const RendererOptions& o) {
  const GLenum binding_prop = GL_BUFFER_BINDING;
  GLint count = 0;
  glGetProgramInterfaceiv(program, GL_SHADER_STORAGE_BLOCK, GL_ACTIVE_RESOURCES, &count);
  for (GLint i = 0; i < count; ++i) {
    GLint binding = 0;
    glGetProgramResourceiv(program, GL_SHADER_STORAGE_BLOCK, GLuint(i), 1, &binding_prop, 1, nullptr,
                           &binding);
    glShaderStorageBlockBinding(program, GLuint(i), GLuint(binding) + o.first_storage_binding);
  }
  glGetProgramInterfaceiv(program, GL_UNIFORM_BLOCK, GL_ACTIVE_RESOURCES, &count);
  for (GLint i = 0; i < count; ++i) {
    GLint binding = 0;
    glGetProgramResourceiv(program, GL_UNIFORM_BLOCK, GLuint(i), 1, &binding_prop, 1, nullptr, &binding);
    glUniformBlockBinding(program, GLuint(i), GLuint(binding) + o.first_uniform_binding);
  }
  if (o.first_texture_unit == 0) return;
  glGetProgramInterfaceiv(program, GL_UNIFORM, GL_ACTIVE_RESOURCES, &count);
  const GLenum props[] = {GL_TYPE, GL_LOCATION};
  for (GLint i = 0; i < count; ++i) {
    GLint v[2] = {};
    glGetProgramResourceiv(program, GL_UNIFORM, GLuint(i), 2, props, 2, nullptr, v);
    const bool sampler = v[0] == GL_SAMPLER_2D || v[0] == GL_SAMPLER_2D_ARRAY;
    if (!sampler || v[1] < 0) continue;
    GLint unit = 0;
    glGetUniformiv(program, v[1], &unit);
    glProgramUniform1i(program, v[1], unit + GLint(o.first_texture_unit));
  }
}

}  // namespace

Status Renderer::init(const RendererOptions& options) {
  options_ = options;
  if (Status s = check_limits(options); !s) return s;
  struct Build {
    Program* out;
    std::initializer_list<const char*> files;
  };
  for (const Build& b :
       {Build{&deform_, {"deform.comp"}}, Build{&face_weights_, {"face_weights.comp"}},
        Build{&gather_, {"gather_weights.comp"}},
        Build{&face_weights_compact_, {"face_weights_compact.comp"}},
        Build{&gather_compact_, {"gather_weights_compact.comp"}},
        Build{&accumulate_, {"accumulate.vert", "accumulate.geom", "accumulate.frag"}},
        Build{&readback_, {"weights_readback.comp"}},
        Build{&uv_raster_, {"uv_raster.vert", "uv_raster.frag"}},
        Build{&blur_, {"fullscreen.vert", "blur.frag"}}, Build{&shade_, {"shade.vert", "shade.frag"}},
        Build{&strain_edge_, {"strain_edge.comp"}}, Build{&strain_faces_, {"strain_faces.comp"}},
        Build{&strain_gather_, {"strain_gather.comp"}}, Build{&strain_finish_, {"strain_finish.comp"}},
        Build{&strain_directional_, {"strain_directional.comp"}},
        Build{&strain_directional_gather_, {"strain_directional_gather.comp"}}}) {
    if (Status error = build_program(*b.out, b.files); !error) return error;
    move_bindings(b.out->id(), options);
  }
  if (Status error = flat_.make_flat_normal(); !error) return error;
  // Array stand-ins for a material without maps, masks or layers: flat, zero, white.
  const ImageView* none[] = {nullptr};
  if (Status error = flat_maps_.upload_normal_maps(none); !error) return error;
  if (Status error = zero_masks_.upload_masks(none); !error) return error;
  static const uint8_t white_texel = 255;
  const ImageView white{&white_texel, 1, 1, 1, 8, 0};
  const ImageView* one[] = {&white};
  if (Status error = white_layers_.upload_layers(one); !error) return error;
  glCreateVertexArrays(1, &empty_vao_);
  glCreateQueries(GL_TIME_ELAPSED, 1, &query_);
  detail::poisson_taps(taps_);
  if (!blur_buffer_)
    glCreateBuffers(1, &blur_buffer_),
        glNamedBufferStorage(blur_buffer_, sizeof(BlurParams), nullptr, GL_DYNAMIC_STORAGE_BIT);
  // llvmpipe's GL_TIME_ELAPSED does not cover compute dispatches (it reports about 1 ns for them), and
  // a CPU renderer's work is CPU time anyway: there, stages are timed between two glFinish calls.
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  wall_clock_timing_ = r && (std::strstr(r, "llvmpipe") || std::strstr(r, "softpipe"));
  return {};
}

void Renderer::begin_timer() {
  if (!timing_) return;
  if (wall_clock_timing_) {
    glFinish();
    timer_start_ = std::chrono::steady_clock::now();
    return;
  }
  glBeginQuery(GL_TIME_ELAPSED, query_);
}

double Renderer::end_timer() {
  if (!timing_) return 0;
  if (wall_clock_timing_) {
    glFinish();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - timer_start_).count();
  }
  glEndQuery(GL_TIME_ELAPSED);
  GLuint64 ns = 0;
  glGetQueryObjectui64v(query_, GL_QUERY_RESULT, &ns);
  return double(ns) * 1e-6;
}

void Renderer::bind_mesh(GpuMesh& mesh) {
  if (mesh.params_dirty_) {
    glNamedBufferSubData(mesh.buffers_[GpuMesh::mesh_params], 0, sizeof(MeshParams), &mesh.params_);
    mesh.params_dirty_ = false;
  }
  glBindBufferBase(GL_UNIFORM_BUFFER, ubo(WR_UBO_MESH), mesh.buffers_[GpuMesh::mesh_params]);
  const struct {
    GpuMesh::Buffer buffer;
    GLuint binding;
  } ssbos[] = {{GpuMesh::vertices, WR_SSBO_VERTICES},
               {GpuMesh::morph_deltas, WR_SSBO_MORPH_DELTAS},
               {GpuMesh::joint_matrices, WR_SSBO_JOINT_MATRICES},
               {GpuMesh::morph_weights, WR_SSBO_MORPH_WEIGHTS},
               {GpuMesh::deformed, WR_SSBO_DEFORMED},
               {GpuMesh::indices, WR_SSBO_INDICES},
               {GpuMesh::face_rest, WR_SSBO_FACE_REST},
               {GpuMesh::face_weights, WR_SSBO_FACE_WEIGHTS},
               {GpuMesh::group_offsets, WR_SSBO_GROUP_OFFSETS},
               {GpuMesh::group_corners, WR_SSBO_GROUP_CORNERS},
               {GpuMesh::gather_corners, WR_SSBO_GATHER_CORNERS},
               {GpuMesh::corner_weights, WR_SSBO_CORNER_WEIGHTS},
               {GpuMesh::face_inverse, WR_SSBO_FACE_INVERSE},
               {GpuMesh::corner_weights16, WR_SSBO_CORNER_WEIGHTS16},
               {GpuMesh::vertex_weights, WR_SSBO_VERTEX_WEIGHTS},
               {GpuMesh::vertex_weights_v, WR_SSBO_VERTEX_WEIGHTS_V}};
  for (const auto& s : ssbos)
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(s.binding), mesh.buffers_[s.buffer]);
  glBindTextureUnit(unit(WR_TEX_ACCUMULATION), mesh.accumulation_texture_);
  glBindTextureUnit(unit(WR_TEX_SMOOTHED), mesh.smoothed_texture_ ? mesh.smoothed_texture_ : flat_.id());
}

void Renderer::ensure_texture_targets(GpuMesh& mesh, uint32_t size) {
  if (mesh.smoothed_size_ == size) return;
  const GLuint textures[] = {mesh.raster_texture_, mesh.smoothed_texture_};
  const GLuint fbos[] = {mesh.raster_fbo_, mesh.smoothed_fbo_};
  glDeleteTextures(2, textures);
  glDeleteFramebuffers(2, fbos);
  GLuint* tex[] = {&mesh.raster_texture_, &mesh.smoothed_texture_};
  GLuint* fbo[] = {&mesh.raster_fbo_, &mesh.smoothed_fbo_};
  for (int i = 0; i < 2; ++i) {
    glCreateTextures(GL_TEXTURE_2D, 1, tex[i]);
    glTextureStorage2D(*tex[i], 1, GL_RG32F, GLsizei(size), GLsizei(size));
    glTextureParameteri(*tex[i], GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(*tex[i], GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(*tex[i], GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(*tex[i], GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glCreateFramebuffers(1, fbo[i]);
    glNamedFramebufferTexture(*fbo[i], GL_COLOR_ATTACHMENT0, *tex[i], 0);
  }
  mesh.smoothed_size_ = size;
}

Status Renderer::supports(const GpuMesh& mesh, const WeightSettings& settings) {
  const StrainOptions& o = settings.strain;
  if (settings.precision == Precision::compact && (settings.path != WeightPath::compute || !o.plain()))
    return Status::failure(Result::unsupported,
                           "--precision compact runs the talk's frame on the compute path (--path compute, "
                           "no --measure, --iterations, --power or --temporal-*)");
  if (o.plain()) return {};
  if (settings.path != WeightPath::compute)
    return Status::failure(
        Result::unsupported,
        "--measure, --iterations, --power and --temporal-* run on the compute path (--path compute)");
  if (o.measure == Measure::directional && !mesh.has_face_uv())
    return Status::failure(
        Result::unsupported,
        "the directional measure needs the mesh's UV coefficients (GpuMesh::upload_strain)");
  if (o.measure == Measure::edge && !mesh.has_edges())
    return Status::failure(Result::unsupported,
                           "the edge measure needs the mesh's edges (GpuMesh::upload_strain)");
  return {};
}

// The mesh's per-update settings (uploaded by bind_mesh when they change).
void Renderer::set_params(GpuMesh& mesh, const WeightSettings& settings, bool strain) {
  MeshParams p = mesh.params_;
  p.weight_path = uint32_t(settings.path);
  p.gain_stretch = settings.gain_stretch;
  p.gain_compress = settings.gain_compress;
  p.strain = strain ? 1u : 0u;
  p.power = strain ? settings.strain.power : 1.0f;
  p.attack = strain ? settings.strain.attack : 0.0f;
  p.release = strain ? settings.strain.release : 0.0f;
  p.dt = settings.dt;
  p.channels = strain && settings.strain.measure == Measure::directional ? 2u : 1u;
  if (std::memcmp(&p, &mesh.params_, sizeof p) != 0) {
    mesh.params_ = p;
    mesh.params_dirty_ = true;
  }
}

// The talk's appendix: per-face weights rasterised in UV space, then the Poisson-disc blur.
void Renderer::run_texture_path(GpuMesh& mesh, const WeightSettings& settings) {
  const GLsizei n = GLsizei(mesh.smoothed_size_);
  const float zero[4] = {0, 0, 0, 0};
  glViewport(0, 0, n, n);
  glBindFramebuffer(GL_FRAMEBUFFER, mesh.raster_fbo_);
  glClearNamedFramebufferfv(mesh.raster_fbo_, GL_COLOR, 0, zero);
  glUseProgram(uv_raster_.id());
  glBindVertexArray(mesh.vao_);
  glDrawElements(GL_TRIANGLES, GLsizei(3 * mesh.face_count()), GL_UNSIGNED_INT, nullptr);
  glBindFramebuffer(GL_FRAMEBUFFER, mesh.smoothed_fbo_);
  glUseProgram(blur_.id());
  BlurParams blur{};
  for (int i = 0; i < 13; ++i) blur.taps[i][0] = taps_[2 * i], blur.taps[i][1] = taps_[2 * i + 1];
  blur.radius = settings.blur_radius;
  glNamedBufferSubData(blur_buffer_, 0, sizeof blur, &blur);
  glBindBufferBase(GL_UNIFORM_BUFFER, ubo(WR_UBO_BLUR), blur_buffer_);
  glBindTextureUnit(unit(WR_TEX_SOURCE), mesh.raster_texture_);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindTextureUnit(unit(WR_TEX_SMOOTHED), mesh.smoothed_texture_);
}

Status Renderer::update_weights(GpuMesh& mesh, const WeightSettings& settings) {
  if (Status refused = supports(mesh, settings); !refused) return refused;
  const bool strain = !settings.strain.plain();
  const bool compact = settings.precision == Precision::compact;  // supports() allows it on this path alone
  set_params(mesh, settings, strain);
  const detail::StateGuard guard(options_.first_texture_unit);
  if (settings.path == WeightPath::texture) ensure_texture_targets(mesh, std::max(8u, settings.texture_size));
  bind_mesh(mesh);
  const size_t V = mesh.vertex_count(), F = mesh.face_count();

  begin_timer();
  glUseProgram(deform_.id());
  glDispatchCompute(groups(V), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  timings_.deform_ms = end_timer();

  begin_timer();
  const bool face_pass = settings.path != WeightPath::geometry || mesh.smoothing() == Smoothing::none;
  if (face_pass) {
    glUseProgram(compact ? face_weights_compact_.id() : face_weights_.id());
    glDispatchCompute(groups(F), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  switch (settings.path) {
    case WeightPath::compute:
      if (strain) {
        run_strain(mesh, settings);
        break;
      }
      glUseProgram(compact ? gather_compact_.id() : gather_.id());
      glDispatchCompute(groups(V), 1, 1);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
      break;
    case WeightPath::geometry: {
      const GLsizei w = GLsizei(mesh.params_.accumulation_width),
                    h = GLsizei((V + size_t(w) - 1) / size_t(w));
      glBindFramebuffer(GL_FRAMEBUFFER, mesh.accumulation_fbo_);
      glViewport(0, 0, w, h);
      const float zero[4] = {0, 0, 0, 0};
      glClearNamedFramebufferfv(mesh.accumulation_fbo_, GL_COLOR, 0, zero);
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE, GL_ONE);
      glUseProgram(accumulate_.id());
      glBindVertexArray(mesh.vao_);
      glDrawElements(GL_TRIANGLES, GLsizei(3 * F), GL_UNSIGNED_INT, nullptr);
      break;
    }
    case WeightPath::texture:
      run_texture_path(mesh, settings);
      break;
  }
  // The host may read the deformed and weight buffers next, by any means (GpuMesh's *_buffer()).
  glMemoryBarrier(GL_ALL_BARRIER_BITS);
  timings_.weights_ms = end_timer();
  return {};
}

// The beyond-the-talk passes in its order (strain.h): the measure's point weights (the area gather with
// mesh.strain set, or the edge pass) into buffer A; each iteration t_f from A, then the gather into B,
// and A and B swap; the response, temporal smoothing and bias from A into the vertex weights.
void Renderer::run_strain(GpuMesh& mesh, const WeightSettings& settings) {
  const size_t V = mesh.vertex_count(), F = mesh.face_count();
  GpuMesh::Buffer a = GpuMesh::points_a, b = GpuMesh::points_b;
  auto pass = [&](const Program& program, size_t n) {
    glUseProgram(program.id());
    glDispatchCompute(groups(n), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  };
  const struct {
    GpuMesh::Buffer buffer;
    GLuint binding;
  } strain_ssbos[] = {
      {GpuMesh::strain_faces, WR_SSBO_STRAIN_FACES}, {GpuMesh::temporal, WR_SSBO_TEMPORAL},
      {GpuMesh::edge_groups, WR_SSBO_EDGE_GROUPS},   {GpuMesh::edge_reps, WR_SSBO_EDGE_REPS},
      {GpuMesh::edge_offsets, WR_SSBO_EDGE_OFFSETS}, {GpuMesh::edges, WR_SSBO_EDGES},
      {GpuMesh::face_uv, WR_SSBO_FACE_UV},           {GpuMesh::vertex_weights_v, WR_SSBO_VERTEX_WEIGHTS_V}};
  for (const auto& e : strain_ssbos)
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(e.binding), mesh.buffers_[e.buffer]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(WR_SSBO_POINTS_OUT), mesh.buffers_[a]);
  if (settings.strain.measure == Measure::directional) {
    pass(strain_directional_, F);
    pass(strain_directional_gather_, V);
  } else {
    pass(settings.strain.measure == Measure::edge ? strain_edge_ : gather_, V);
  }
  for (uint32_t i = 0; i < settings.strain.iterations; ++i) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(WR_SSBO_POINTS_IN), mesh.buffers_[a]);
    pass(strain_faces_, F);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(WR_SSBO_POINTS_OUT), mesh.buffers_[b]);
    pass(strain_gather_, V);
    std::swap(a, b);
  }
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, ssbo(WR_SSBO_POINTS_IN), mesh.buffers_[a]);
  pass(strain_finish_, V);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  // A frame with smoothing leaves a history for the next; one without ends it (as TemporalState does).
  const uint32_t started = settings.strain.temporal() ? 1u : 0u;
  if (mesh.params_.temporal_started != started) {
    mesh.params_.temporal_started = started;
    mesh.params_dirty_ = true;
  }
}

void Renderer::read_vertex_weights(GpuMesh& mesh, std::vector<float>& out) {
  const detail::StateGuard guard(options_.first_texture_unit);
  bind_mesh(mesh);
  if (mesh.params_.weight_path != WR_PATH_COMPUTE) {
    glUseProgram(readback_.id());
    glDispatchCompute(groups(mesh.vertex_count()), 1, 1);
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
  out.resize(mesh.vertex_count());
  glGetNamedBufferSubData(mesh.buffers_[GpuMesh::vertex_weights], 0, GLsizeiptr(out.size() * sizeof(float)),
                          out.data());
  if (mesh.params_.channels == 2 && mesh.params_.weight_path == WR_PATH_COMPUTE) {  // (s_u, s_v) interleaved
    std::vector<float> v(out.size());
    glGetNamedBufferSubData(mesh.buffers_[GpuMesh::vertex_weights_v], 0, GLsizeiptr(v.size() * sizeof(float)),
                            v.data());
    out.resize(2 * v.size());
    for (size_t i = v.size(); i-- > 0;) out[2 * i + 1] = v[i], out[2 * i] = out[i];
  }
}

void Renderer::read_face_weights(GpuMesh& mesh, std::vector<float>& out) {
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> pairs(2 * mesh.face_count());
  glGetNamedBufferSubData(mesh.buffers_[GpuMesh::face_weights], 0, GLsizeiptr(pairs.size() * sizeof(float)),
                          pairs.data());
  out.resize(mesh.face_count());
  for (size_t f = 0; f < out.size(); ++f) out[f] = pairs[2 * f];
}

// The material's part of the frame (the animated wrinkles' weights, maps, masks, the dynamic and directional roles,
// the layers, the flags), and its textures bound.
void Renderer::bind_material(const Material& material, FrameParams& frame) {
  // Per mask m and half h a mat4 whose column j holds map 4h + j's weights of the mask's four regions.
  for (size_t k = 0; k < WR_MAX_MAPS; ++k)
    for (size_t r = 0; r < WR_MAX_REGIONS; ++r)
      frame.map_weights[(k / 4) * WR_MAX_MASKS + r / 4][k % 4][r % 4] =
          material.map_weights[k * WR_MAX_REGIONS + r];
  const Texture* maps = material.maps && material.maps->layers() ? material.maps : &flat_maps_;
  const Texture* masks = material.masks && material.masks->layers() ? material.masks : &zero_masks_;
  frame.mask_count = std::min({material.mask_count, masks->layers(), uint32_t(WR_MAX_MASKS)});
  frame.map_count = std::min<uint32_t>(material.map_count, WR_MAX_MAPS);
  frame.map_layers = material.maps ? std::min(maps->layers(), frame.map_count) : 0;
  frame.stretch_map = std::min<uint32_t>(material.stretch_map, WR_MAX_MAPS);
  frame.compress_map = std::min<uint32_t>(material.compress_map, WR_MAX_MAPS);
  frame.map_xy = maps->two_channel_layers();
  auto role = [](uint32_t map, uint32_t fallback) {
    return std::min<uint32_t>(map < WR_MAX_MAPS ? map : fallback, WR_MAX_MAPS);
  };
  frame.compress_u_map = role(material.compress_u_map, material.compress_map);
  frame.compress_v_map = role(material.compress_v_map, material.compress_map);
  frame.stretch_u_map = role(material.stretch_u_map, material.stretch_map);
  frame.stretch_v_map = role(material.stretch_v_map, material.stretch_map);
  frame.blend_mode = uint32_t(material.blend);
  const Texture* base = material.base ? material.base : &flat_;
  const bool color_layers = material.layers && material.color_layers && material.color_layers->layers();
  const bool occlusion_layers =
      material.layers && material.occlusion_layers && material.occlusion_layers->layers();
  // Only the variants the layers hold (layer 1 + k for map k).
  auto held = [](const Texture* t) {
    return t->layers() > 1 ? (1u << std::min<uint32_t>(t->layers() - 1, WR_MAX_MAPS)) - 1u : 0u;
  };
  frame.color_variants = color_layers ? material.color_variants & held(material.color_layers) : 0;
  frame.occlusion_variants =
      occlusion_layers ? material.occlusion_variants & held(material.occlusion_layers) : 0;
  frame.flags = (material.animated ? WR_FLAG_ANIMATED : 0u) | (material.dynamic ? WR_FLAG_DYNAMIC : 0u) |
                (material.albedo_map ? WR_FLAG_ALBEDO_MAP : 0u) | (color_layers ? WR_FLAG_COLOR_LAYERS : 0u) |
                (occlusion_layers ? WR_FLAG_OCCLUSION_LAYERS : 0u) |
                (material.occlusion_map ? WR_FLAG_OCCLUSION_MAP : 0u) |
                (material.occlusion_on_color_uv ? WR_FLAG_OCCLUSION_COLOR_UV : 0u) |
                (material.green == Green::directx ? WR_FLAG_DIRECTX : 0u) |
                (base->two_channel() ? WR_FLAG_BASE_XY : 0u);
  glBindTextureUnit(unit(WR_TEX_BASE), base->id());
  glBindTextureUnit(unit(WR_TEX_MAPS), maps->id());
  glBindTextureUnit(unit(WR_TEX_MASKS), masks->id());
  glBindTextureUnit(unit(WR_TEX_COLOR_LAYERS),
                    color_layers ? material.color_layers->id() : white_layers_.id());
  glBindTextureUnit(unit(WR_TEX_OCCLUSION_LAYERS),
                    occlusion_layers ? material.occlusion_layers->id() : white_layers_.id());
  glBindTextureUnit(unit(WR_TEX_ALBEDO), material.albedo_map ? material.albedo_map->id() : flat_.id());
  glBindTextureUnit(unit(WR_TEX_OCCLUSION),
                    material.occlusion_map ? material.occlusion_map->id() : flat_.id());
  frame.occlusion_strength = material.occlusion_strength;
}

void Renderer::draw(GpuMesh& mesh, const Material& material, const DrawDesc& desc, RenderTarget& target) {
  const detail::StateGuard guard(options_.first_texture_unit);
  bind_mesh(mesh);
  FrameParams frame{};
  const float aspect = float(target.width()) / float(target.height());
  const Mat4 view = look_at(desc.camera.eye, desc.camera.target, desc.camera.up);
  const Mat4 projection = perspective(desc.camera.fov_y_degrees * std::numbers::pi_v<float> / 180.0f, aspect,
                                      desc.camera.near_plane, desc.camera.far_plane);
  const Mat4 view_projection = multiply(projection, view);
  std::memcpy(frame.view_projection, view_projection.data(), 64);
  std::memcpy(frame.model, desc.model.data(), 64);
  for (int k = 0; k < 3; ++k) {
    frame.camera_position[k] = desc.camera.eye[k];
    frame.light_direction[k] = desc.light_direction[k];
    frame.light_color[k] = 1.0f;
    frame.albedo[k] = material.albedo[k];
  }
  frame.camera_position[3] = 1;
  frame.light_direction[3] = desc.light_intensity;
  const float sky[3] = {0.42f, 0.46f, 0.52f}, ground[3] = {0.16f, 0.13f, 0.11f};
  for (int k = 0; k < 3; ++k) {
    frame.sky_color[k] = sky[k];
    frame.ground_color[k] = ground[k];
  }
  frame.albedo[3] = material.roughness;
  frame.view = uint32_t(desc.view);
  bind_material(material, frame);
  frame.exposure = desc.exposure;
  frame.normal_scale = material.normal_scale;
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k) {
      frame.base_uv[r][k] = material.base_uv[r][k];
      frame.albedo_uv[r][k] = material.albedo_uv[r][k];
      frame.map_uv[r][k] = material.map_uv[r][k];
      frame.occlusion_uv[r][k] = material.occlusion_uv[r][k];
    }
  if (!frame_buffer_) {
    glCreateBuffers(1, &frame_buffer_);
    glNamedBufferStorage(frame_buffer_, sizeof(FrameParams), nullptr, GL_DYNAMIC_STORAGE_BIT);
  }
  glNamedBufferSubData(frame_buffer_, 0, sizeof frame, &frame);
  glBindBufferBase(GL_UNIFORM_BUFFER, ubo(WR_UBO_FRAME), frame_buffer_);

  begin_timer();
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer());
  glViewport(0, 0, GLsizei(target.width()), GLsizei(target.height()));
  const float clear[4] = {desc.clear_color[0], desc.clear_color[1], desc.clear_color[2], 1.0f};
  const float depth = 1.0f;
  if (desc.clear) {
    glClearNamedFramebufferfv(target.framebuffer(), GL_COLOR, 0, clear);
    glClearNamedFramebufferfv(target.framebuffer(), GL_DEPTH, 0, &depth);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glUseProgram(shade_.id());
  glBindVertexArray(mesh.vao_);
  glDrawElements(GL_TRIANGLES, GLsizei(3 * mesh.face_count()), GL_UNSIGNED_INT, nullptr);
  timings_.shading_ms = end_timer();
}

}  // namespace wr::gl
