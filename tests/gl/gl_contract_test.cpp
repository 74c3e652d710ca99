// The GL layer's contract with a host's context (docs/gl-contract.md): the renderer
// leaves the state it changes as it found it, and an adopted context gets no debug callback unless asked.
#include <epoxy/gl.h>

#include <array>

#include "gl_fixture.h"

namespace wr::gl::test {
namespace {

using GlContract = GlTest;

// The state docs/gl-contract.md promises to restore, read back from the GL.
struct State {
  GLint program, vao, draw_fbo, read_fbo, viewport[4], depth_func, blend_rgb, blend_alpha, src_rgb, dst_rgb,
      src_alpha, dst_alpha, pack, unpack;
  GLboolean depth, blend, cull;
  static State read() {
    State s{};
    glGetIntegerv(GL_CURRENT_PROGRAM, &s.program);
    glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &s.vao);
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &s.draw_fbo);
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &s.read_fbo);
    glGetIntegerv(GL_VIEWPORT, s.viewport);
    glGetIntegerv(GL_DEPTH_FUNC, &s.depth_func);
    glGetIntegerv(GL_BLEND_EQUATION_RGB, &s.blend_rgb);
    glGetIntegerv(GL_BLEND_EQUATION_ALPHA, &s.blend_alpha);
    glGetIntegerv(GL_BLEND_SRC_RGB, &s.src_rgb);
    glGetIntegerv(GL_BLEND_DST_RGB, &s.dst_rgb);
    glGetIntegerv(GL_BLEND_SRC_ALPHA, &s.src_alpha);
    glGetIntegerv(GL_BLEND_DST_ALPHA, &s.dst_alpha);
    glGetIntegerv(GL_PACK_ALIGNMENT, &s.pack);
    glGetIntegerv(GL_UNPACK_ALIGNMENT, &s.unpack);
    s.depth = glIsEnabled(GL_DEPTH_TEST);
    s.blend = glIsEnabled(GL_BLEND);
    s.cull = glIsEnabled(GL_CULL_FACE);
    return s;
  }
  bool operator==(const State&) const = default;
};

TEST_F(GlContract, RendererLeavesTheHostsStateAsItFoundIt) {
  Instance inst;
  inst.load(asset("sleeve.glb"));
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  // A host's state, none of it the GL's defaults: its own framebuffer, VAO and program bound, blending
  // and culling on with unusual functions, depth test off, odd pixel alignments and viewport.
  GLuint fbo = 0, color = 0, vao = 0;
  glCreateRenderbuffers(1, &color);
  glNamedRenderbufferStorage(color, GL_RGBA8, 64, 64);
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferRenderbuffer(fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glCreateVertexArrays(1, &vao);
  const GLuint program = glCreateProgram();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glBindVertexArray(vao);
  glEnable(GL_BLEND);
  glBlendEquationSeparate(GL_FUNC_SUBTRACT, GL_MAX);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_DST_COLOR);
  glEnable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDepthFunc(GL_GEQUAL);
  glPixelStorei(GL_PACK_ALIGNMENT, 8);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
  glViewport(3, 5, 17, 19);
  const State before = State::read();
  ASSERT_EQ(before.draw_fbo, GLint(fbo));

  for (const auto& [path, name] : kWeightPathNames) {
    EXPECT_EQ(renderer_->update_weights(inst.gpu, {.path = path}).message, "");
    std::vector<float> w;
    renderer_->read_vertex_weights(inst.gpu, w);
    EXPECT_TRUE(State::read() == before)
        << "after update_weights and read_vertex_weights, " << to_string(path);
  }
  RenderTarget target;
  ASSERT_EQ(target.create(32, 24, 1).message, "");
  DrawDesc desc;
  desc.camera.eye[1] = desc.camera.target[1] = 0.5f;
  renderer_->draw(inst.gpu, Material{}, desc, target);
  EXPECT_TRUE(State::read() == before) << "after draw";
  std::vector<uint8_t> rgba;
  target.read_rgba8(rgba);
  EXPECT_TRUE(State::read() == before) << "after read_rgba8";
  Texture texture;
  io::Image image;
  image.width = image.height = 3;
  image.channels = 3;
  image.bits = 8;
  image.pixels.assign(27, 128);
  EXPECT_EQ(texture.upload_normal_map(image.view()).message, "");
  EXPECT_TRUE(State::read() == before) << "after a texture upload";

  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ZERO);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glDeleteProgram(program);
  glDeleteVertexArrays(1, &vao);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &color);
}

TEST(GlContractAdopt, AdoptedContextGetsNoDebugCallbackUnlessAsked) {
  Status error;
  std::unique_ptr<Context> owner = Context::create_headless(error, {.debug = false});
  ASSERT_TRUE(owner) << error.message;
  void* callback = reinterpret_cast<void*>(1);
  {
    std::unique_ptr<Context> adopted = Context::adopt_current(error);
    ASSERT_TRUE(adopted) << error.message;
    glGetPointerv(GL_DEBUG_CALLBACK_FUNCTION, &callback);
    EXPECT_EQ(callback, nullptr);
    EXPECT_FALSE(glIsEnabled(GL_DEBUG_OUTPUT));
  }
  {
    std::unique_ptr<Context> adopted = Context::adopt_current(error, {.debug = true});
    ASSERT_TRUE(adopted) << error.message;
    glGetPointerv(GL_DEBUG_CALLBACK_FUNCTION, &callback);
    EXPECT_NE(callback, nullptr);
  }
  glGetPointerv(GL_DEBUG_CALLBACK_FUNCTION, &callback);
  EXPECT_EQ(callback, nullptr) << "the callback is removed with the adopting Context";
}

}  // namespace
}  // namespace wr::gl::test
