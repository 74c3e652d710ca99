// Off-screen targets (src/gl/render_target.cpp): the read-back's rows run top to bottom, with and
// without multisampling, and a size the GL cannot take is refused with its code.
#include <epoxy/gl.h>

#include "gl_fixture.h"

namespace wr::gl::test {
namespace {

using RenderTargets = GlTest;

TEST_F(RenderTargets, ReadBackRowsRunTopToBottom) {
  for (uint32_t samples : {1u, 4u}) {
    RenderTarget target;
    ASSERT_EQ(target.create(8, 6, samples).message, "");
    EXPECT_EQ(target.width(), 8u);
    EXPECT_EQ(target.height(), 6u);
    // GL's y runs up: clear everything blue, then the bottom two GL rows red with a scissor.
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target.framebuffer());
    glViewport(0, 0, 8, 6);
    glClearColor(0, 0, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(0, 0, 8, 2);
    glClearColor(1, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    std::vector<uint8_t> rgba;
    target.read_rgba8(rgba);
    ASSERT_EQ(rgba.size(), 8u * 6u * 4u);
    for (uint32_t y = 0; y < 6; ++y) {
      const uint8_t* p = &rgba[(y * 8 + 3) * 4];
      const bool red = y >= 4;  // the image's last two rows are GL's first two
      EXPECT_EQ(p[0], red ? 255 : 0) << "row " << y << ", " << samples << " samples";
      EXPECT_EQ(p[2], red ? 0 : 255) << "row " << y;
    }
  }
}

TEST_F(RenderTargets, SizesTheGlCannotTakeAreRefused) {
  RenderTarget target;
  EXPECT_EQ(target.create(0, 16).code, Result::too_large);
  EXPECT_EQ(target.create(1u << 30, 16).code, Result::too_large);
}

}  // namespace
}  // namespace wr::gl::test
