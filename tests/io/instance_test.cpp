// A mesh node as one welded surface (src/io/instance.cpp): primitives concatenated in order, their
// vertex numbers offset, and the bias from the source the rig names.
#include "wrinkles/io/instance.h"

#include <gtest/gtest.h>

#include "../temp_folder.h"
#include "gltf_builder.h"

namespace wr::io {
namespace {

// Two one-triangle primitives on one mesh; the second has COLOR_0 (g = 0.75 -> bias 2 * 0.75 - 1).
Scene two_primitives(const wr::test::TempFolder& dir, const LoadOptions& options = {}) {
  test::GltfBuilder b;
  const int p0 = b.vec3({0, 0, 0, 1, 0, 0, 0, 1, 0}), p1 = b.vec3({0, 0, 1, 1, 0, 1, 0, 1, 1});
  const int i0 = b.indices({0, 1, 2}), i1 = b.indices({2, 1, 0});
  const int color = b.floats({1, 0.75f, 0, 1, 1, 0.75f, 0, 1, 1, 0.75f, 0, 1}, "VEC4", 4);
  nlohmann::json mesh;
  mesh["primitives"] =
      nlohmann::json::array({{{"attributes", {{"POSITION", p0}}}, {"indices", i0}},
                             {{"attributes", {{"POSITION", p1}, {"COLOR_0", color}}}, {"indices", i1}}});
  b.j["meshes"] = nlohmann::json::array({mesh});
  b.scene({b.node({{"mesh", 0}})});
  b.j["asset"] = {{"version", "2.0"}};
  b.finish();
  Scene scene;
  EXPECT_EQ(load_gltf(b.write_gltf(dir.path.string(), "two"), scene, options).message, "");
  return scene;
}

// In the file's order the concatenation is the files' indices offset by 3 for the second
// primitive. Reordered for the kernel (VertexOrder::always), the second primitive's vertices are
// renumbered in the order its face first uses them (file vertex 2, 1, 0 become 0, 1, 2): its indices
// read 3, 4, 5, file_order names the instance vertex of each file vertex (5, 4, 3 for file vertices
// 3, 4, 5), and through it the indices are the file's again.
TEST(Instance, PrimitivesConcatenateWithOffsetIndices) {
  wr::test::TempFolder dir;
  const std::vector<uint32_t> first = {0, 3, 6}, indices = {0, 1, 2, 5, 4, 3};
  std::vector<std::string> warnings;
  {
    const Scene scene = two_primitives(dir, {.vertex_order = VertexOrder::file});
    const InstanceMesh m = make_instance_mesh(scene, 0, BiasSource::attribute, warnings);
    EXPECT_EQ(m.vertex_count(), 6u);
    EXPECT_EQ(m.first_vertex, first);
    EXPECT_EQ(m.indices, indices);
    EXPECT_EQ(file_order(scene, m), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_TRUE(m.bias.empty());  // no _WRINKLE_BIAS anywhere
  }
  const Scene scene = two_primitives(dir, {.vertex_order = VertexOrder::always});
  const InstanceMesh m = make_instance_mesh(scene, 0, BiasSource::attribute, warnings);
  EXPECT_EQ(m.first_vertex, first);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  const std::vector<uint32_t> order = file_order(scene, m);
  EXPECT_EQ(order, (std::vector<uint32_t>{0, 1, 2, 5, 4, 3}));
  std::vector<uint32_t> file_index(6), back;
  for (uint32_t k = 0; k < 6; ++k) file_index[order[k]] = k;
  for (uint32_t i : m.indices) back.push_back(file_index[i]);
  EXPECT_EQ(back, indices);
  for (uint32_t k = 0; k < 6; ++k)  // the positions moved with their vertices: file vertex 3 is (0, 0, 1)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(m.rest[3 * order[k] + c],
                (k < 3 ? scene.meshes[0].primitives[0].positions
                       : std::vector<float>{0, 0, 1, 1, 0, 1, 0, 1, 1})[3 * (k % 3) + c])
          << "file vertex " << k;
  EXPECT_TRUE(warnings.empty());
}

TEST(Instance, BiasFromAColourChannelAndNone) {
  wr::test::TempFolder dir;
  const Scene scene = two_primitives(dir);
  std::vector<std::string> warnings;
  const InstanceMesh g = make_instance_mesh(scene, 0, BiasSource::color_g, warnings);
  ASSERT_EQ(g.bias.size(), 6u);
  for (int v = 0; v < 3; ++v) EXPECT_EQ(g.bias[size_t(v)], 0.0f);  // the first primitive has no COLOR_0
  for (int v = 3; v < 6; ++v) EXPECT_FLOAT_EQ(g.bias[size_t(v)], 0.5f);
  ASSERT_EQ(warnings.size(), 1u);  // and says so
  EXPECT_NE(warnings[0].find("primitive 0: no COLOR_0"), std::string::npos) << warnings[0];
  warnings.clear();
  EXPECT_TRUE(make_instance_mesh(scene, 0, BiasSource::none, warnings).bias.empty());
  EXPECT_TRUE(warnings.empty());
}

}  // namespace
}  // namespace wr::io
