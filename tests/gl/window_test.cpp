// The backend in a GLFW window (the viewer's case) and in a context someone else made current: the
// same Renderer gives the same weights as headless. Needs a display; CTest runs this under Xvfb
// (gl.window_under_xvfb), and a plain run without DISPLAY skips it unless WRINKLES_REQUIRE_DISPLAY
// is set.
#include <epoxy/gl.h>
#include <cstdlib>

#include "gl_fixture.h"
#include "wrinkles/gl/window.h"

namespace wr::gl::test {
namespace {

TEST(Window, RendererRunsInAGlfwWindowAndMatchesTheCpu) {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) {
    if (std::getenv("WRINKLES_REQUIRE_DISPLAY"))
      FAIL() << "no DISPLAY although WRINKLES_REQUIRE_DISPLAY is set";
    GTEST_SKIP() << "no display (gl.window_under_xvfb runs this under Xvfb)";
  }
  Status error;
  std::unique_ptr<Window> window = Window::open("wrinkles test", 64, 48, error, false);
  ASSERT_TRUE(window) << error.message;
  EXPECT_NE(window->context().version().find("4."), std::string::npos) << window->context().version();
  Renderer renderer;
  ASSERT_EQ(renderer.init().message, "");
  Instance inst;
  inst.load(asset("sleeve.glb"));
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  EXPECT_EQ(renderer.update_weights(inst.gpu, {.path = WeightPath::compute}).message, "");
  std::vector<float> gpu;
  renderer.read_vertex_weights(inst.gpu, gpu);
  const std::vector<float> cpu = inst.cpu_weights(pose);
  ASSERT_EQ(gpu.size(), cpu.size());
  for (size_t v = 0; v < cpu.size(); ++v) ASSERT_NEAR(gpu[v], cpu[v], 1e-6f) << v;
  // Draw into the window's own framebuffer once (what the viewer does every frame).
  RenderTarget target;
  ASSERT_EQ(target.create(64, 48, 1).message, "");
  renderer.draw(inst.gpu, Material{}, DrawDesc{}, target);
  glBlitNamedFramebuffer(target.framebuffer(), 0, 0, 0, 64, 48, 0, 0, 64, 48, GL_COLOR_BUFFER_BIT,
                         GL_NEAREST);
  window->swap_buffers();
  EXPECT_TRUE(window->context().check_errors("drawing in a window"));
}

TEST(Window, AdoptCurrentTakesSomeoneElsesContext) {
  Status error;
  std::unique_ptr<Context> owner = Context::create_headless(error);
  ASSERT_TRUE(owner) << error.message;
  std::unique_ptr<Context> adopted = Context::adopt_current(error);
  ASSERT_TRUE(adopted) << error.message;
  EXPECT_EQ(adopted->renderer(), owner->renderer());
  Renderer renderer;
  EXPECT_EQ(renderer.init().message, "");
}

}  // namespace
}  // namespace wr::gl::test
