// The headless context (src/gl/context.cpp): an OpenGL 4.5 core context on EGL, GL errors found and
// counted by check_errors, debug messages collected when asked for.
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "wrinkles/gl/context.h"

namespace wr::gl {
namespace {

TEST(Context, HeadlessIsOpenGl45Core) {
  Status error;
  const std::unique_ptr<Context> context = Context::create_headless(error, {.debug = true});
  ASSERT_TRUE(context) << error.message;
  EXPECT_TRUE(error.ok());
  EXPECT_GE(epoxy_gl_version(), 45);
  GLint mask = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT);
  EXPECT_FALSE(context->renderer().empty());
  EXPECT_NE(context->version().find("4."), std::string::npos) << context->version();
}

TEST(Context, CheckErrorsFindsAndCountsAGlError) {
  Status error;
  const std::unique_ptr<Context> context = Context::create_headless(error, {.debug = true});
  ASSERT_TRUE(context) << error.message;
  EXPECT_TRUE(context->check_errors("nothing yet"));
  const size_t before = context->error_count();
  glEnable(GLenum(0x7fff));  // not a capability: GL_INVALID_ENUM
  EXPECT_FALSE(context->check_errors("the test's bad enum"));
  EXPECT_GT(context->error_count(), before);
  bool named = false;
  for (const std::string& m : context->take_messages())
    named |= m.find("the test's bad enum") != std::string::npos;
  EXPECT_TRUE(named) << "the message says where the error was found";
  EXPECT_TRUE(context->take_messages().empty()) << "taken once";
}

}  // namespace
}  // namespace wr::gl
