// Shader build errors name the file and line (issue: "shader compile and link errors reported with
// the shader's file name and line"), and the C++ block layouts equal what the GL reports.
#include <epoxy/gl.h>
#include <cstddef>

#include "gl_fixture.h"

namespace wr::gl::test {
namespace {

using Programs = GlTest;

TEST(ShaderLog, TranslatesTheThreeCommonSpellings) {
  const std::vector<std::string> files = {"shade.frag", "common.glsl"};
  EXPECT_EQ(translate_log("0:12(5): error: `foo' undeclared\n", files),
            "shade.frag:12: error: `foo' undeclared");
  EXPECT_EQ(translate_log("1(7) : error C1008: undefined variable \"x\"\n", files),
            "common.glsl:7: error C1008: undefined variable \"x\"");
  EXPECT_EQ(translate_log("ERROR: 0:3: 'y' : undeclared identifier\nERROR: 1 compilation errors.\n", files),
            "shade.frag:3: error: 'y' : undeclared identifier; ERROR: 1 compilation errors.");
}

TEST_F(Programs, CompileErrorNamesTheFileAndLine) {
  Program p;
  const std::string text = "#version 450\nout vec4 c;\nvoid main() {\n  c = vec4(undeclared_thing);\n}\n";
  const std::string error = build_program_from_source(p, {{GL_FRAGMENT_SHADER, "broken.frag", text}}).message;
  EXPECT_FALSE(p);
  EXPECT_NE(error.find("broken.frag:4:"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
  context_->take_messages();  // the driver's debug output reported the same compile error
}

TEST_F(Programs, ErrorAfterAnIncludeStillNamesTheRightLine) {
  Program p;
  const std::string text =
      "#version 450\n#include \"wrinkles_shared.h\"\n#include \"wrinkles.glsl\"\nout vec4 c;\nvoid main() {\n"
      "  c = vec4(wr_blend(WR_BLEND_RNM, vec3(0, 0, 1), nope), 1.0);\n}\n";
  const std::string error = build_program_from_source(p, {{GL_FRAGMENT_SHADER, "mine.frag", text}}).message;
  EXPECT_NE(error.find("mine.frag:6:"), std::string::npos) << error;
  context_->take_messages();
}

TEST_F(Programs, MissingIncludeIsReported) {
  Program p;
  const Status error = build_program_from_source(
      p, {{GL_FRAGMENT_SHADER, "x.frag", "#version 450\n\n#include \"nowhere.glsl\"\nvoid main() {}\n"}});
  EXPECT_EQ(error.code, Result::gpu_error);
  EXPECT_EQ(error.message, "x.frag:3: cannot include \"nowhere.glsl\"");
}

TEST_F(Programs, LinkErrorNamesTheShaders) {
  Program p;
  const std::string error =
      build_program_from_source(
          p,
          {{GL_VERTEX_SHADER, "a.vert",
            "#version 450\nout vec3 q;\nvoid main() { q = vec3(1); gl_Position = vec4(0); }\n"},
           {GL_FRAGMENT_SHADER, "b.frag", "#version 450\nin vec4 q;\nout vec4 c;\nvoid main() { c = q; }\n"}})
          .message;
  EXPECT_NE(error.find("a.vert + b.frag: link failed"), std::string::npos) << error;
  context_->take_messages();
}

GLint offset_of(GLuint program, GLenum interface, const char* name) {
  const GLuint index = glGetProgramResourceIndex(program, interface, name);
  if (index == GL_INVALID_INDEX) return -1;
  const GLenum property = GL_OFFSET;
  GLint value = -1;
  glGetProgramResourceiv(program, interface, index, 1, &property, 1, nullptr, &value);
  return value;
}

// The GL's offsets of the std140 / std430 members are the C++ structs' offsetof (gpu_types.h).
TEST_F(Programs, BlockLayoutsMatchTheCppStructs) {
  Program shade, gather;
  ASSERT_EQ(build_program(shade, {"shade.vert", "shade.frag"}).message, "");
  ASSERT_EQ(build_program(gather, {"gather_weights.comp"}).message, "");
  const struct {
    const char* name;
    size_t offset;
  } frame[] = {{"FrameParams.view_projection", offsetof(FrameParams, view_projection)},
               {"FrameParams.model", offsetof(FrameParams, model)},
               {"FrameParams.camera_position", offsetof(FrameParams, camera_position)},
               {"FrameParams.light_direction", offsetof(FrameParams, light_direction)},
               {"FrameParams.light_color", offsetof(FrameParams, light_color)},
               {"FrameParams.sky_color", offsetof(FrameParams, sky_color)},
               {"FrameParams.ground_color", offsetof(FrameParams, ground_color)},
               {"FrameParams.albedo", offsetof(FrameParams, albedo)},
               {"FrameParams.map_weights[0]", offsetof(FrameParams, map_weights)},
               {"FrameParams.view", offsetof(FrameParams, view)},
               {"FrameParams.mask_count", offsetof(FrameParams, mask_count)},
               {"FrameParams.blend_mode", offsetof(FrameParams, blend_mode)},
               {"FrameParams.flags", offsetof(FrameParams, flags)},
               {"FrameParams.exposure", offsetof(FrameParams, exposure)},
               {"FrameParams.normal_scale", offsetof(FrameParams, normal_scale)},
               {"FrameParams.base_uv[0]", offsetof(FrameParams, base_uv)},
               {"FrameParams.map_count", offsetof(FrameParams, map_count)},
               {"FrameParams.map_layers", offsetof(FrameParams, map_layers)},
               {"FrameParams.stretch_map", offsetof(FrameParams, stretch_map)},
               {"FrameParams.compress_map", offsetof(FrameParams, compress_map)},
               {"FrameParams.map_xy", offsetof(FrameParams, map_xy)},
               {"FrameParams.color_variants", offsetof(FrameParams, color_variants)},
               {"FrameParams.occlusion_variants", offsetof(FrameParams, occlusion_variants)},
               {"FrameParams.compress_u_map", offsetof(FrameParams, compress_u_map)},
               {"FrameParams.stretch_v_map", offsetof(FrameParams, stretch_v_map)},
               {"FrameParams.albedo_uv[0]", offsetof(FrameParams, albedo_uv)},
               {"FrameParams.map_uv[0]", offsetof(FrameParams, map_uv)},
               {"FrameParams.occlusion_strength", offsetof(FrameParams, occlusion_strength)},
               {"FrameParams.occlusion_uv[0]", offsetof(FrameParams, occlusion_uv)}};
  for (const auto& m : frame) EXPECT_EQ(offset_of(shade.id(), GL_UNIFORM, m.name), GLint(m.offset)) << m.name;
  const struct {
    const char* name;
    size_t offset;
  } mesh[] = {{"MeshParams.vertex_count", offsetof(MeshParams, vertex_count)},
              {"MeshParams.face_count", offsetof(MeshParams, face_count)},
              {"MeshParams.morph_count", offsetof(MeshParams, morph_count)},
              {"MeshParams.influences", offsetof(MeshParams, influences)},
              {"MeshParams.joint_count", offsetof(MeshParams, joint_count)},
              {"MeshParams.skinned", offsetof(MeshParams, skinned)},
              {"MeshParams.smoothing", offsetof(MeshParams, smoothing)},
              {"MeshParams.accumulation_width", offsetof(MeshParams, accumulation_width)},
              {"MeshParams.inv_scale", offsetof(MeshParams, inv_scale)},
              {"MeshParams.gain_stretch", offsetof(MeshParams, gain_stretch)},
              {"MeshParams.gain_compress", offsetof(MeshParams, gain_compress)},
              {"MeshParams.weight_path", offsetof(MeshParams, weight_path)},
              {"MeshParams.strain", offsetof(MeshParams, strain)},
              {"MeshParams.temporal_started", offsetof(MeshParams, temporal_started)},
              {"MeshParams.power", offsetof(MeshParams, power)},
              {"MeshParams.dt", offsetof(MeshParams, dt)},
              {"MeshParams.attack", offsetof(MeshParams, attack)},
              {"MeshParams.release", offsetof(MeshParams, release)},
              {"MeshParams.channels", offsetof(MeshParams, channels)},
              {"MeshParams.three", offsetof(MeshParams, three)},
              {"MeshParams.rest_origin", offsetof(MeshParams, rest_origin)}};
  for (const auto& m : mesh) EXPECT_EQ(offset_of(gather.id(), GL_UNIFORM, m.name), GLint(m.offset)) << m.name;
  const struct {
    const char* name;
    size_t offset;
  } vertex[] = {{"vertices[0].rest", offsetof(VertexIn, rest)},
                {"vertices[0].normal", offsetof(VertexIn, normal)},
                {"vertices[0].tangent", offsetof(VertexIn, tangent)},
                {"vertices[0].uv", offsetof(VertexIn, uv)},
                {"vertices[0].group", offsetof(VertexIn, group)},
                {"vertices[0].point", offsetof(VertexIn, point)},
                {"vertices[0].joints0", offsetof(VertexIn, joints0)},
                {"vertices[0].joints1", offsetof(VertexIn, joints1)},
                {"vertices[0].weights0", offsetof(VertexIn, weights0)},
                {"vertices[0].weights1", offsetof(VertexIn, weights1)},
                {"vertices[0].influences", offsetof(VertexIn, influences)},
                {"vertices[0].color_rg", offsetof(VertexIn, color_rg)},
                {"vertices[0].color_ba", offsetof(VertexIn, color_ba)},
                {"vertices[0].color_uv", offsetof(VertexIn, color_uv)}};
  Program deform;
  ASSERT_EQ(build_program(deform, {"deform.comp"}).message, "");
  for (const auto& m : vertex)
    EXPECT_EQ(offset_of(deform.id(), GL_BUFFER_VARIABLE, m.name), GLint(m.offset)) << m.name;
  const GLuint index = glGetProgramResourceIndex(deform.id(), GL_BUFFER_VARIABLE, "vertices[0].rest");
  const GLenum property = GL_TOP_LEVEL_ARRAY_STRIDE;
  GLint stride = 0;
  glGetProgramResourceiv(deform.id(), GL_BUFFER_VARIABLE, index, 1, &property, 1, nullptr, &stride);
  EXPECT_EQ(stride, GLint(sizeof(VertexIn)));
  for (const auto& [name, offset] : {std::pair{"deformed[0].position", offsetof(DeformedVertex, position)},
                                     std::pair{"deformed[0].normal", offsetof(DeformedVertex, normal)},
                                     std::pair{"deformed[0].tangent", offsetof(DeformedVertex, tangent)}})
    EXPECT_EQ(offset_of(deform.id(), GL_BUFFER_VARIABLE, name), GLint(offset)) << name;
  Program blur;
  ASSERT_EQ(build_program(blur, {"fullscreen.vert", "blur.frag"}).message, "");
  EXPECT_EQ(offset_of(blur.id(), GL_UNIFORM, "BlurParams.taps[0]"), GLint(offsetof(BlurParams, taps)));
  EXPECT_EQ(offset_of(blur.id(), GL_UNIFORM, "BlurParams.radius"), GLint(offsetof(BlurParams, radius)));
}

}  // namespace
}  // namespace wr::gl::test
