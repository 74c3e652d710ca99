// A host's unusual GL state, one piece at a time: with each set, the library's weights (every path),
// its image (draw + read-back) and an uploaded texture must be byte-identical to a clean context's,
// with no GL error (the fixture's debug output catches one), and the host's state must be as it set
// it afterwards. The expected values are the same calls on the clean context (an independent path:
// the GL's own initial state). Under AddressSanitizer (CI's sanitizer build) the pack row length case
// is also the check that glReadPixels never writes past the library's buffer.
#include <epoxy/gl.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "gl_fixture.h"
#include "state_guard.h"

namespace wr::gl::test {
namespace {

using GlHostState = GlTest;

// What the library produces: weights of every path, a small shaded image, a texture's texels.
struct Outputs {
  std::vector<std::vector<float>> weights;
  std::vector<uint8_t> image;
  std::vector<uint8_t> texels;
  bool operator==(const Outputs&) const = default;
};

// A 5 x 3 RGB normal map of varied codes: 15 bytes a row, so row lengths and alignments matter.
io::Image odd_image() {
  io::Image image;
  image.width = 5;
  image.height = 3;
  image.channels = 3;
  image.bits = 8;
  for (int i = 0; i < 45; ++i) image.pixels.push_back(uint8_t(40 + 4 * i));
  return image;
}

// Read by the test on a clean state (pack state at its initial values, no pack buffer).
std::vector<uint8_t> texels_of(const Texture& texture) {
  std::vector<uint8_t> out(size_t(texture.width()) * texture.height() * 4);
  glGetTextureImage(texture.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(out.size()), out.data());
  return out;
}

// A fingerprint of the host's state, read with the test's own queries (not the library's table).
std::vector<GLint> host_state() {
  std::vector<GLint> s;
  GLint active = GL_TEXTURE0;
  glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
  auto get = [&](GLenum name, int count = 1) {
    GLint v[4] = {};
    glGetIntegerv(name, v);
    s.insert(s.end(), v, v + count);
  };
  for (GLenum cap :
       {GL_BLEND, GL_SCISSOR_TEST, GL_STENCIL_TEST, GL_DEPTH_TEST, GL_CULL_FACE, GL_RASTERIZER_DISCARD,
        GL_PRIMITIVE_RESTART, GL_PRIMITIVE_RESTART_FIXED_INDEX, GL_DEPTH_CLAMP, GL_FRAMEBUFFER_SRGB,
        GL_PROGRAM_POINT_SIZE, GL_SAMPLE_ALPHA_TO_COVERAGE, GL_DITHER})
    s.push_back(glIsEnabled(cap));
  for (GLenum name : {GL_PACK_ROW_LENGTH,
                      GL_PACK_SKIP_PIXELS,
                      GL_PACK_SKIP_ROWS,
                      GL_PACK_ALIGNMENT,
                      GL_UNPACK_ROW_LENGTH,
                      GL_UNPACK_SKIP_PIXELS,
                      GL_UNPACK_SKIP_ROWS,
                      GL_UNPACK_ALIGNMENT,
                      GL_PIXEL_PACK_BUFFER_BINDING,
                      GL_PIXEL_UNPACK_BUFFER_BINDING,
                      GL_SHADER_STORAGE_BUFFER_BINDING,
                      GL_UNIFORM_BUFFER_BINDING,
                      GL_ARRAY_BUFFER_BINDING,
                      GL_QUERY_BUFFER_BINDING,
                      GL_BLEND_SRC_RGB,
                      GL_BLEND_DST_RGB,
                      GL_DEPTH_FUNC,
                      GL_FRONT_FACE,
                      GL_CULL_FACE_MODE,
                      GL_CLIP_ORIGIN,
                      GL_CLIP_DEPTH_MODE,
                      GL_PROVOKING_VERTEX,
                      GL_CLAMP_READ_COLOR,
                      GL_ACTIVE_TEXTURE,
                      GL_DEPTH_WRITEMASK,
                      GL_STENCIL_WRITEMASK,
                      GL_CURRENT_PROGRAM,
                      GL_VERTEX_ARRAY_BINDING,
                      GL_DRAW_FRAMEBUFFER_BINDING})
    get(name);
  get(GL_COLOR_WRITEMASK, 4);
  get(GL_POLYGON_MODE, 2);
  get(GL_VIEWPORT, 4);
  get(GL_SCISSOR_BOX, 4);
  GLfloat range[2], point = 0;
  glGetFloatv(GL_DEPTH_RANGE, range);
  glGetFloatv(GL_POINT_SIZE, &point);
  s.push_back(GLint(range[0] * 1000));
  s.push_back(GLint(range[1] * 1000));
  s.push_back(GLint(point * 1000));
  for (GLuint unit = 0; unit < 11; ++unit) {
    glActiveTexture(GL_TEXTURE0 + unit);
    get(GL_SAMPLER_BINDING);
  }
  glActiveTexture(GLenum(active));
  return s;
}

struct Perturbation {
  const char* name;
  std::function<void()> set, unset;
};

class HostState {
 public:
  HostState() {
    glCreateBuffers(1, &buffer_);
    glNamedBufferData(buffer_, 1 << 20, nullptr, GL_STREAM_COPY);
    glCreateSamplers(1, &sampler_);
    glSamplerParameteri(sampler_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glSamplerParameteri(sampler_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glSamplerParameteri(sampler_, GL_TEXTURE_WRAP_S, GL_MIRRORED_REPEAT);
    glSamplerParameteri(sampler_, GL_TEXTURE_WRAP_T, GL_MIRRORED_REPEAT);
  }
  ~HostState() {
    glDeleteSamplers(1, &sampler_);
    glDeleteBuffers(1, &buffer_);
  }
  std::vector<Perturbation> all() const {
    const GLuint b = buffer_, smp = sampler_;
    auto store = [](GLenum name, GLint value, GLint initial) {
      return Perturbation{"", [=] { glPixelStorei(name, value); }, [=] { glPixelStorei(name, initial); }};
    };
    auto cap = [](GLenum c, bool on = true) {
      return Perturbation{"", [=] { on ? glEnable(c) : glDisable(c); },
                          [=] { on ? glDisable(c) : glEnable(c); }};
    };
    std::vector<std::pair<const char*, Perturbation>> list = {
        {"pack row length 200", store(GL_PACK_ROW_LENGTH, 200, 0)},
        {"pack skip pixels 3", store(GL_PACK_SKIP_PIXELS, 3, 0)},
        {"pack skip rows 2", store(GL_PACK_SKIP_ROWS, 2, 0)},
        {"pack alignment 8", store(GL_PACK_ALIGNMENT, 8, 4)},
        {"unpack row length 100", store(GL_UNPACK_ROW_LENGTH, 100, 0)},
        {"unpack skip pixels 1", store(GL_UNPACK_SKIP_PIXELS, 1, 0)},
        {"unpack skip rows 1", store(GL_UNPACK_SKIP_ROWS, 1, 0)},
        {"unpack alignment 8", store(GL_UNPACK_ALIGNMENT, 8, 4)},
        {"pixel pack buffer",
         {"", [=] { glBindBuffer(GL_PIXEL_PACK_BUFFER, b); }, [] { glBindBuffer(GL_PIXEL_PACK_BUFFER, 0); }}},
        {"pixel unpack buffer",
         {"", [=] { glBindBuffer(GL_PIXEL_UNPACK_BUFFER, b); },
          [] { glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0); }}},
        {"query buffer",
         {"", [=] { glBindBuffer(GL_QUERY_BUFFER, b); }, [] { glBindBuffer(GL_QUERY_BUFFER, 0); }}},
        {"generic storage and uniform buffers",
         {"",
          [=] {
            glBindBuffer(GL_SHADER_STORAGE_BUFFER, b), glBindBuffer(GL_UNIFORM_BUFFER, b),
                glBindBuffer(GL_ARRAY_BUFFER, b);
          },
          [] {
            glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0), glBindBuffer(GL_UNIFORM_BUFFER, 0),
                glBindBuffer(GL_ARRAY_BUFFER, 0);
          }}},
        {"blending one + one",
         {"", [] { glEnable(GL_BLEND), glBlendFunc(GL_ONE, GL_ONE); },
          [] { glDisable(GL_BLEND), glBlendFunc(GL_ONE, GL_ZERO); }}},
        {"scissor 4 x 4",
         {"", [] { glEnable(GL_SCISSOR_TEST), glScissor(1, 1, 4, 4); },
          [] { glDisable(GL_SCISSOR_TEST), glScissor(0, 0, 64, 64); }}},
        {"colour mask without green", {"", [] { glColorMask(1, 0, 1, 1); }, [] { glColorMask(1, 1, 1, 1); }}},
        {"depth mask off", {"", [] { glDepthMask(GL_FALSE); }, [] { glDepthMask(GL_TRUE); }}},
        {"stencil test that never passes",
         {"", [] { glEnable(GL_STENCIL_TEST), glStencilFunc(GL_NEVER, 0, 0xff); },
          [] { glDisable(GL_STENCIL_TEST), glStencilFunc(GL_ALWAYS, 0, ~0u); }}},
        {"rasterizer discard", cap(GL_RASTERIZER_DISCARD)},
        {"clip control upper-left, 0..1",
         {"", [] { glClipControl(GL_UPPER_LEFT, GL_ZERO_TO_ONE); },
          [] { glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE); }}},
        {"polygon mode line",
         {"", [] { glPolygonMode(GL_FRONT_AND_BACK, GL_LINE); },
          [] { glPolygonMode(GL_FRONT_AND_BACK, GL_FILL); }}},
        {"primitive restart at index 0",
         {"", [] { glEnable(GL_PRIMITIVE_RESTART), glPrimitiveRestartIndex(0); },
          [] { glDisable(GL_PRIMITIVE_RESTART), glPrimitiveRestartIndex(0); }}},
        {"primitive restart fixed index", cap(GL_PRIMITIVE_RESTART_FIXED_INDEX)},
        {"cull front faces, clockwise front",
         {"", [] { glEnable(GL_CULL_FACE), glCullFace(GL_FRONT), glFrontFace(GL_CW); },
          [] { glDisable(GL_CULL_FACE), glCullFace(GL_BACK), glFrontFace(GL_CCW); }}},
        {"depth test greater, range 0.5..1, clamp",
         {"",
          [] {
            glEnable(GL_DEPTH_TEST), glDepthFunc(GL_GREATER), glDepthRange(0.5, 1.0),
                glEnable(GL_DEPTH_CLAMP);
          },
          [] {
            glDisable(GL_DEPTH_TEST), glDepthFunc(GL_LESS), glDepthRange(0.0, 1.0), glDisable(GL_DEPTH_CLAMP);
          }}},
        {"framebuffer sRGB", cap(GL_FRAMEBUFFER_SRGB)},
        {"program point size, point size 5",
         {"", [] { glEnable(GL_PROGRAM_POINT_SIZE), glPointSize(5.0f); },
          [] { glDisable(GL_PROGRAM_POINT_SIZE), glPointSize(1.0f); }}},
        {"first-vertex convention",
         {"", [] { glProvokingVertex(GL_FIRST_VERTEX_CONVENTION); },
          [] { glProvokingVertex(GL_LAST_VERTEX_CONVENTION); }}},
        {"read colour clamped",
         {"", [] { glClampColor(GL_CLAMP_READ_COLOR, GL_TRUE); },
          [] { glClampColor(GL_CLAMP_READ_COLOR, GL_FIXED_ONLY); }}},
        {"alpha to coverage", cap(GL_SAMPLE_ALPHA_TO_COVERAGE)},
        {"samplers on units 0-10",
         {"",
          [=] {
            for (GLuint u = 0; u < 11; ++u) glBindSampler(u, smp);
          },
          [] {
            for (GLuint u = 0; u < 11; ++u) glBindSampler(u, 0);
          }}},
        {"active texture unit 6",
         {"", [] { glActiveTexture(GL_TEXTURE6); }, [] { glActiveTexture(GL_TEXTURE0); }}},
    };
    std::vector<Perturbation> out;
    for (auto& [name, p] : list) out.push_back({name, p.set, p.unset});
    return out;
  }

 private:
  GLuint buffer_ = 0, sampler_ = 0;
};

Outputs run_library(Renderer& renderer, Instance& inst) {
  Outputs out;
  for (const auto& [path, name] : kWeightPathNames) {
    EXPECT_EQ(renderer.update_weights(inst.gpu, {.path = path}).message, "");
    renderer.read_vertex_weights(inst.gpu, out.weights.emplace_back());
  }
  RenderTarget target;
  EXPECT_EQ(target.create(40, 30, 1).message, "");
  DrawDesc desc;
  desc.camera.eye[1] = desc.camera.target[1] = 0.5f;
  desc.model = inst.display;
  renderer.draw(inst.gpu, Material{}, desc, target);
  target.read_rgba8(out.image);
  Texture texture;
  const io::Image image = odd_image();
  EXPECT_EQ(texture.upload_normal_map(image.view()).message, "");
  const GLint error = GLint(glGetError());
  EXPECT_EQ(error, GL_NO_ERROR);
  // The texture is read back by the test, after the perturbation is undone: kept alive through out.
  out.texels.resize(size_t(texture.width()) * texture.height() * 4);
  {
    GLint pack_buffer = 0, row = 0, skip_p = 0, skip_r = 0, align = 4;
    glGetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &pack_buffer);
    glGetIntegerv(GL_PACK_ROW_LENGTH, &row);
    glGetIntegerv(GL_PACK_SKIP_PIXELS, &skip_p);
    glGetIntegerv(GL_PACK_SKIP_ROWS, &skip_r);
    glGetIntegerv(GL_PACK_ALIGNMENT, &align);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0), glPixelStorei(GL_PACK_SKIP_PIXELS, 0),
        glPixelStorei(GL_PACK_SKIP_ROWS, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    out.texels = texels_of(texture);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, GLuint(pack_buffer));
    glPixelStorei(GL_PACK_ROW_LENGTH, row), glPixelStorei(GL_PACK_SKIP_PIXELS, skip_p),
        glPixelStorei(GL_PACK_SKIP_ROWS, skip_r);
    glPixelStorei(GL_PACK_ALIGNMENT, align);
  }
  return out;
}

TEST_F(GlHostState, EachPieceOfUnusualHostStateChangesNothing) {
  Instance inst;
  inst.load(asset("sleeve.glb"));
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  HostState host;
  const Outputs clean = run_library(*renderer_, inst);
  ASSERT_EQ(clean.weights.size(), std::size(kWeightPathNames));
  ASSERT_EQ(clean.image.size(), 40u * 30 * 4);
  size_t lit = 0;
  for (size_t i = 0; i < clean.image.size(); i += 4) lit += clean.image[i] != clean.image[0];
  ASSERT_GT(lit, 50u) << "the clean image shows the sleeve";
  ASSERT_EQ(host.all().size(), 31u) << "docs/gl-contract.md and docs/engine.md count them";
  for (const Perturbation& p : host.all()) {
    p.set();
    const std::vector<GLint> before = host_state();
    const Outputs got = run_library(*renderer_, inst);
    EXPECT_EQ(host_state(), before) << p.name << ": the host's state changed";
    p.unset();
    EXPECT_TRUE(got.weights == clean.weights) << p.name << ": weights differ";
    EXPECT_TRUE(got.image == clean.image) << p.name << ": the image differs";
    EXPECT_TRUE(got.texels == clean.texels) << p.name << ": the uploaded texture differs";
  }
}

// A host binds the library's buffers in its own work without a read-back through the library: the
// weights buffer holds what read_vertex_weights returns (compute path), the deformed buffer the CPU
// core's deformation within float rounding (the GPU skins in its own order).
TEST_F(GlHostState, TheHostReadsTheWeightAndDeformedBuffersDirectly) {
  Instance inst;
  inst.load(asset("sleeve.glb"));
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  EXPECT_EQ(renderer_->update_weights(inst.gpu, {.path = WeightPath::compute}).message, "");
  const size_t V = inst.gpu.vertex_count();
  ASSERT_NE(inst.gpu.vertex_weights_buffer(), 0u);
  std::vector<float> direct(V), deformed(4 * 3 * V);
  glGetNamedBufferSubData(inst.gpu.vertex_weights_buffer(), 0, GLsizeiptr(V * sizeof(float)), direct.data());
  glGetNamedBufferSubData(inst.gpu.deformed_buffer(), 0, GLsizeiptr(V * sizeof(DeformedVertex)),
                          deformed.data());
  std::vector<float> read;
  renderer_->read_vertex_weights(inst.gpu, read);
  EXPECT_EQ(direct, read);
  EXPECT_EQ(direct, inst.cpu_weights(pose));
  std::vector<std::vector<float>> per_primitive;
  io::deform_instance(inst.scene, inst.node, pose, per_primitive);
  std::vector<float> cpu;
  io::concatenate(per_primitive, cpu);
  float worst = 0;
  for (size_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::fabs(deformed[12 * v + size_t(k)] - cpu[3 * v + size_t(k)]));
  EXPECT_LT(worst, 1e-4f);
}

// Binding points and texture units chosen at run time: a renderer whose ranges start at 8 storage
// bindings, 4 uniform bindings and 16 texture units gives the same bytes as the default one, and the
// host's own objects on the slots below those ranges stay bound.
TEST_F(GlHostState, BindingRangesChosenAtRunTimeChangeNothingButWhereTheyAre) {
  const RendererOptions moved{
      .first_storage_binding = 8, .first_uniform_binding = 4, .first_texture_unit = 16};
  GLint ssbos = 0, ubos = 0, units = 0;
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &ssbos);
  glGetIntegerv(GL_MAX_UNIFORM_BUFFER_BINDINGS, &ubos);
  glGetIntegerv(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, &units);
  ASSERT_GE(ssbos, 32) << "llvmpipe offers more; this test needs it";
  ASSERT_GE(ubos, 7);
  ASSERT_GE(units, 27);
  Renderer renderer;
  ASSERT_EQ(renderer.init(moved).message, "");
  Instance inst;
  inst.load(asset("sleeve.glb"));
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  const Outputs want = run_library(*renderer_, inst);
  // The host's buffers on storage slots 0-7 and uniform slots 0-3, its textures on units 0-15.
  GLuint buffer = 0, texture = 0;
  glCreateBuffers(1, &buffer);
  glNamedBufferData(buffer, 256, nullptr, GL_STATIC_DRAW);
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  glTextureStorage2D(texture, 1, GL_RGBA8, 1, 1);
  for (GLuint i = 0; i < 8; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, buffer);
  for (GLuint i = 0; i < 4; ++i) glBindBufferBase(GL_UNIFORM_BUFFER, i, buffer);
  for (GLuint i = 0; i < 16; ++i) glBindTextureUnit(i, texture);
  const Outputs got = run_library(renderer, inst);
  EXPECT_TRUE(got == want) << "the moved renderer's weights, image or texture differ";
  for (GLuint i = 0; i < 8; ++i) {
    GLint bound = 0;
    glGetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, i, &bound);
    EXPECT_EQ(GLuint(bound), buffer) << "storage slot " << i;
  }
  for (GLuint i = 0; i < 4; ++i) {
    GLint bound = 0;
    glGetIntegeri_v(GL_UNIFORM_BUFFER_BINDING, i, &bound);
    EXPECT_EQ(GLuint(bound), buffer) << "uniform slot " << i;
  }
  for (GLuint i = 0; i < 16; ++i) {
    GLint bound = 0;
    glGetIntegeri_v(GL_TEXTURE_BINDING_2D, i, &bound);
    EXPECT_EQ(GLuint(bound), texture) << "texture unit " << i;
  }
  for (GLuint i = 0; i < 8; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, 0);
  for (GLuint i = 0; i < 4; ++i) glBindBufferBase(GL_UNIFORM_BUFFER, i, 0);
  for (GLuint i = 0; i < 16; ++i) glBindTextureUnit(i, 0);
  glDeleteTextures(1, &texture);
  glDeleteBuffers(1, &buffer);
  // A range past the context's limit is refused by name.
  Renderer too_far;
  const Status s = too_far.init({.first_storage_binding = uint32_t(ssbos)});
  EXPECT_EQ(s.code, Result::gpu_error);
  EXPECT_EQ(s.message, "the renderer needs GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS >= " +
                           std::to_string(ssbos + RendererOptions::kStorageBindings) + ", this context has " +
                           std::to_string(ssbos));
}

TEST(GlHostStateDocs, TheContractListsEveryEntryOfTheStateTable) {
  std::ifstream file(std::string(WRINKLES_SOURCE_DIR) + "/docs/gl-contract.md");
  ASSERT_TRUE(file);
  std::stringstream text;
  text << file.rdbuf();
  const std::string doc = text.str();
  auto listed = [&](const std::string& name) { return doc.find("`" + name + "`") != std::string::npos; };
  for (const auto& c : detail::kCapabilities) EXPECT_TRUE(listed(c.name)) << c.name;
  for (const auto& p : detail::kPixelStore) EXPECT_TRUE(listed(p.text)) << p.text;
  for (const auto& b : detail::kBufferTargets) EXPECT_TRUE(listed(b.name)) << b.name;
  EXPECT_NE(doc.find("units 0-5 and 7-10"), std::string::npos);
  EXPECT_EQ(std::size(detail::kTextureUnits), 10u) << "units 0-5 and 7-10, as the contract says";
}

}  // namespace
}  // namespace wr::gl::test
