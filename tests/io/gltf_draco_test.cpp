// KHR_draco_mesh_compression (src/io/gltf_draco.cpp) on the real tool's output: draco_transcoder's copy
// of Blender's sleeve (assets/compressed/make_assets.sh) decodes to the same surface, and a corrupt
// stream is an error naming the primitive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "file_weights.h"

namespace wr::io {
namespace {

using test::kAssets;
using test::rest_of;
using test::TempFolder;
using test::weights_of;
using test::write_text;

TEST(GltfDraco, SleeveMatchesBlendersVertexByVertex) {
  // draco_transcoder (the Draco library's own tool) at its defaults quantises positions to 11 bits
  // over the 2 m tube (1 mm steps) and may reorder vertices. Each decoded vertex is matched to the
  // original vertex nearest its rest position (within a step), and their weights must agree:
  // a 1 mm move of a corner of a 4 cm x 4 cm face changes its area by at most about 2.5 %, but most
  // corners move far less: measured 0.0015 (WRINKLES_TEST_VERBOSE=1 prints it), held to 0.005.
  const std::string draco = kAssets + "compressed/sleeve_draco.glb", blender = kAssets + "blender/sleeve.glb";
  Scene scene;
  ASSERT_EQ(load_gltf(draco, scene).message, "");
  EXPECT_EQ(scene.meshes[0].primitives[0].vertex_count, 672u);
  EXPECT_EQ(scene.meshes[0].primitives[0].uv0.size(), 2u * 672);
  const std::vector<float> wd = weights_of(draco, 0.8f), wb = weights_of(blender, 0.8f);
  const std::vector<float> rd = rest_of(draco), rb = rest_of(blender);
  ASSERT_EQ(wd.size(), wb.size());
  float worst = 0;
  for (size_t v = 0; v < wd.size(); ++v) {
    size_t best = 0;
    float best_d = 1e30f;
    for (size_t u = 0; u < wb.size(); ++u) {
      const float dx = rd[3 * v] - rb[3 * u], dy = rd[3 * v + 1] - rb[3 * u + 1],
                  dz = rd[3 * v + 2] - rb[3 * u + 2];
      const float d = dx * dx + dy * dy + dz * dz;
      if (d < best_d) {
        best_d = d;
        best = u;
      }
    }
    ASSERT_LT(std::sqrt(best_d), 1.5e-3f) << "vertex " << v;
    worst = std::max(worst, std::fabs(wd[v] - wb[best]));
  }
  EXPECT_LT(worst, 0.005f);
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("draco sleeve: largest weight difference %g\n", double(worst));
  EXPECT_GT(*std::max_element(wd.begin(), wd.end()), 0.1f);  // it does bend
}

TEST(GltfDraco, CorruptDataIsAnErrorNamingThePrimitive) {
  TempFolder dir;
  std::ifstream in(kAssets + "compressed/sleeve_draco.glb", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  uint32_t json_length;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  const size_t stream = 20 + json_length + 8;  // the BIN chunk's data: the Draco stream comes first
  ASSERT_EQ(bytes.substr(stream, 5), "DRACO");
  for (size_t i = stream + 5; i < stream + 200; ++i) bytes[i] = char(0x5A);
  const std::string path = write_text(dir, "corrupt.glb", bytes);
  Scene scene;
  const std::string error = load_gltf(path, scene).message;
  EXPECT_NE(error.find(path + ": meshes[0].primitives[0]: KHR_draco_mesh_compression: "), std::string::npos)
      << error;
}

}  // namespace
}  // namespace wr::io
