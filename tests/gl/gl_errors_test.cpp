// GL errors raised during an upload come back as a Status (gpu_error) naming the error and the
// upload, never an ok with a broken texture or buffer: a GL that runs out of memory is simulated by
// replacing epoxy's glGetError entry point for the duration of one call (the GL itself is real; only
// the error it reports is injected). Errors a host left pending before the call are not the upload's.
#include <epoxy/gl.h>

#include <deque>

#include "gl_fixture.h"
#include "wrinkles/procedural.h"

namespace wr::gl::test {
namespace {

using GlErrors = GlTest;

// glGetError answering from a script: after `clean` calls that report nothing (the upload's entry),
// it reports `inject` once, then nothing.
struct FakeErrors {
  static inline std::deque<GLenum> script;
  static inline decltype(epoxy_glGetError) real = nullptr;
  static GLenum EPOXY_CALLSPEC next() {
    if (script.empty()) return GL_NO_ERROR;
    const GLenum e = script.front();
    script.pop_front();
    return e;
  }
  explicit FakeErrors(std::deque<GLenum> answers) {
    script = std::move(answers);
    real = epoxy_glGetError;
    epoxy_glGetError = &next;
  }
  ~FakeErrors() { epoxy_glGetError = real; }
};

TEST_F(GlErrors, AnOutOfMemoryTextureUploadIsAStatus) {
  const uint8_t texels[4 * 3] = {128, 128, 255, 128, 128, 255, 128, 128, 255, 128, 128, 255};
  Texture texture;
  Status status;
  {
    // Entry: no pending error; after the calls: GL_OUT_OF_MEMORY.
    const FakeErrors fake({GL_NO_ERROR, GL_OUT_OF_MEMORY, GL_NO_ERROR});
    status = texture.upload_normal_map({texels, 2, 2, 3, 8, 0});
  }
  EXPECT_EQ(status.code, Result::gpu_error);
  EXPECT_EQ(status.message,
            "the GL reported GL_OUT_OF_MEMORY while uploading a 2x2 8-bit texture (out of GPU memory)");
  EXPECT_EQ(texture.id(), 0u);  // nothing half made is kept
  // The same upload with a GL that reports nothing succeeds.
  EXPECT_EQ(texture.upload_normal_map({texels, 2, 2, 3, 8, 0}).message, "");
  EXPECT_NE(texture.id(), 0u);
}

TEST_F(GlErrors, AnOutOfMemoryMeshUploadIsAStatusAndAHostsPendingErrorIsNot) {
  Instance inst;
  inst.load(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb");
  {
    const FakeErrors fake({GL_NO_ERROR, GL_OUT_OF_MEMORY, GL_NO_ERROR});
    const Status status = inst.gpu.upload(inst.data, inst.topology);
    EXPECT_EQ(status.code, Result::gpu_error);
    EXPECT_NE(status.message.find("GL_OUT_OF_MEMORY while uploading the mesh (672 vertices"),
              std::string::npos)
        << status.message;
  }
  // A host's own error, pending before the upload (a bad enum of its own), is cleared, not reported.
  glEnable(GL_TEXTURE_1D_ARRAY);  // not a capability: GL_INVALID_ENUM
  EXPECT_EQ(inst.gpu.upload(inst.data, inst.topology).message, "");
  // The debug output saw the host's error (the one this test made on purpose), and nothing else.
  const std::vector<std::string> messages = context_->take_messages();
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_NE(messages[0].find("GL_INVALID_ENUM in glEnable"), std::string::npos) << messages[0];
}

}  // namespace
}  // namespace wr::gl::test
