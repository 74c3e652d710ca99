// Extensions and loading limits on files made by the real tools: gltfpack 0.18's
// KHR_mesh_quantization and EXT_meshopt_compression copies of Blender's sleeve
// (assets/compressed/make_assets.sh), and small hand-written files for the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../temp_folder.h"
#include "file_weights.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"

namespace wr::io {
namespace {

using test::kAssets;
using test::TempFolder;
using test::weights_of;
using test::write_text;

TEST(GltfExtensions, QuantizedSleeveBendsLikeBlendersOwn) {
  // KHR_mesh_quantization: 14-bit integer positions with the dequantisation in the node and the
  // inverse bind matrices. gltfpack reorders vertices, so compare what does not depend on order: the
  // vertex count, and the inner elbow's strongest compression and the outer's strongest stretch
  // (quantisation moves positions by 1/16383 of the box, so areas agree to about 1e-3).
  const std::vector<float> quantized = weights_of(kAssets + "compressed/sleeve_quantized.glb", 0.8f);
  const std::vector<float> blender = weights_of(kAssets + "blender/sleeve.glb", 0.8f);
  ASSERT_EQ(quantized.size(), blender.size());
  const auto [qlo, qhi] = std::minmax_element(quantized.begin(), quantized.end());
  const auto [blo, bhi] = std::minmax_element(blender.begin(), blender.end());
  EXPECT_GT(*bhi, 0.1f);
  EXPECT_LT(*blo, -0.05f);
  EXPECT_NEAR(*qhi, *bhi, 2e-3);
  EXPECT_NEAR(*qlo, *blo, 2e-3);
}

TEST(GltfExtensions, MeshoptDecodesToTheUncompressedBytes) {
  // gltfpack -c and -cf compress the quantised file's views losslessly (no filters on positions), so
  // the weights are bit-identical to the uncompressed quantised file's; -cc adds lossy filters to the
  // animation (quaternion rotations), which moves weights by about 1e-4. The .gltf variant reads its
  // compressed data from an external .bin.
  const std::vector<float> plain = weights_of(kAssets + "compressed/sleeve_quantized.glb", 0.8f);
  ASSERT_FALSE(plain.empty());
  for (const char* name : {"sleeve_meshopt.glb", "sleeve_meshopt_cf.glb"}) {
    const std::vector<float> w = weights_of(kAssets + "compressed/" + name, 0.8f);
    ASSERT_EQ(w.size(), plain.size()) << name;
    for (size_t v = 0; v < w.size(); ++v) ASSERT_EQ(w[v], plain[v]) << name << " vertex " << v;
  }
  const std::vector<float> cc = weights_of(kAssets + "compressed/sleeve_meshopt_cc.gltf", 0.8f);
  ASSERT_EQ(cc.size(), plain.size());
  float worst = 0;
  for (size_t v = 0; v < cc.size(); ++v) worst = std::max(worst, std::fabs(cc[v] - plain[v]));
  EXPECT_LT(worst, 1e-3f);
}

TEST(GltfExtensions, TextureTransformOnTheNormalTextureWorkedOutOnPaper) {
  // offset (0.5, 0.25), rotation pi/2, scale (2, 3): M = T R S with R = [cos sin; -sin cos] gives
  //   [cos * 2, sin * 3, 0.5; -sin * 2, cos * 3, 0.25] = [0, 3, 0.5; -2, 0, 0.25].
  TempFolder dir;
  const std::string path = write_text(
      dir, "transform.gltf",
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_texture_transform"],"extensionsRequired":["KHR_texture_transform"],)"
      R"("textures":[{}],"materials":[{"normalTexture":{"index":0,"extensions":{"KHR_texture_transform":)"
      R"({"offset":[0.5,0.25],"rotation":1.5707963267948966,"scale":[2,3]}}}},{"normalTexture":{"index":0,"texCoord":1}},)"
      R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.25,0],"scale":[4,4],"texCoord":1}}}}},)"
      R"({"normalTexture":{"index":0,"texCoord":3}}]})");
  Scene scene;
  ASSERT_EQ(load_gltf(path, scene).message, "");
  const float expected[2][3] = {{0, 3, 0.5f}, {-2, 0, 0.25f}};
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(scene.materials[0].normal_uv[r][k], expected[r][k], 1e-6) << r << "," << k;
  EXPECT_EQ(scene.materials[1].normal_uv[0][0], 1.0f);  // none: identity
  EXPECT_EQ(scene.materials[1].normal_texcoord, 1);     // TEXCOORD_1 is read as such
  // The base colour's own transform and set (the extension's texCoord wins): rotation 0, so
  // M = [4, 0, 0.25; 0, 4, 0]; without a normal texture the rig's maps follow it.
  const float colour[2][3] = {{4, 0, 0.25f}, {0, 4, 0}};
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(scene.materials[2].base_color_uv[r][k], colour[r][k], 1e-6) << r << "," << k;
      EXPECT_NEAR(scene.materials[2].map_uv()[r][k], colour[r][k], 1e-6) << r << "," << k;
      EXPECT_EQ(scene.materials[0].map_uv()[r][k],
                scene.materials[0].normal_uv[r][k]);  // a normal texture: its transform
    }
  EXPECT_EQ(scene.materials[2].base_color_texcoord, 1);
  EXPECT_EQ(scene.materials[2].map_texcoord(), 1);
  // A set past TEXCOORD_1 is read as TEXCOORD_0, with a word.
  EXPECT_EQ(scene.materials[3].normal_texcoord, 0);
  bool warned = false;
  for (const std::string& w : scene.warnings)
    warned |= w.find("materials[3]: a texture reads TEXCOORD_3") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(GltfExtensions, UnsupportedRequiredExtensionIsNamed) {
  TempFolder dir;
  const std::string path = write_text(dir, "basis.gltf",
                                      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_texture_basisu"],)"
                                      R"("extensionsRequired":["KHR_texture_basisu"]})");
  Scene scene;
  const Status status = load_gltf(path, scene);
  EXPECT_EQ(status.code, Result::unsupported);
  const std::string& error = status.message;
  EXPECT_NE(error.find(path + ": requires the extension KHR_texture_basisu"), std::string::npos) << error;
  EXPECT_NE(error.find("EXT_meshopt_compression"), std::string::npos) << error;  // says what is supported
  // Merely used (not required) is fine.
  const std::string used =
      write_text(dir, "used.gltf", R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_texture_basisu"]})");
  EXPECT_EQ(load_gltf(used, scene).message, "");
}

TEST(GltfExtensions, TruncatedGlbSaysHowManyBytes) {
  TempFolder dir;
  std::ifstream in(kAssets + "blender/sleeve.glb", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string path = write_text(dir, "cut.glb", bytes.substr(0, bytes.size() / 2));
  Scene scene;
  const Status status = load_gltf(path, scene);
  EXPECT_EQ(status.code, Result::data_too_short);
  const std::string& error = status.message;
  EXPECT_NE(error.find(path + ": truncated: the .glb header says " + std::to_string(bytes.size()) +
                       " bytes, the file has " + std::to_string(bytes.size() / 2)),
            std::string::npos)
      << error;
}

TEST(GltfExtensions, AFewHundredBytesCannotAskForGigabytes) {
  // 268435456 VEC3 floats without a bufferView: 3 GB of zeros that the file does not store. Refused
  // at once with the limit named (before the fix this allocated 6.3 GB of doubles for 30 s).
  TempFolder dir;
  const std::string path = write_text(
      dir, "huge.gltf",
      R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":268435456,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})");
  EXPECT_LT(std::filesystem::file_size(path), 300u);
  Scene scene;
  const auto start = std::chrono::steady_clock::now();
  const std::string error = load_gltf(path, scene).message;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));  // a hang, not a timing claim
  EXPECT_NE(error.find("values that it does not store"), std::string::npos) << error;
  EXPECT_NE(error.find(std::to_string(kMaxUnstoredValues)), std::string::npos) << error;

  // A count the limit allows still loads (a primitive of 1000 vertices at the origin).
  const std::string small = write_text(
      dir, "zeros.gltf",
      R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":999,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})");
  ASSERT_EQ(load_gltf(small, scene).message, "");
  EXPECT_EQ(scene.meshes[0].primitives[0].vertex_count, 999u);

  // Many morph targets without POSITION on a buffer-less mesh: each spends the same budget.
  std::string targets;
  for (int t = 0; t < 400; ++t) targets += std::string(t ? "," : "") + "{}";
  const std::string morphs = write_text(
      dir, "morphs.gltf",
      R"({"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":100000,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"targets":[)" +
          targets + R"(]}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})");
  EXPECT_NE(load_gltf(morphs, scene).message.find("values that it does not store"), std::string::npos);
}

TEST(GltfExtensions, MeshoptFallbackCannotClaimMoreThanItsDataJustifies) {
  // The fallback buffer's byteLength is what the decoder allocates: 2 GB claimed against 4 kB of
  // compressed data is refused, naming the limit.
  TempFolder dir;
  std::ifstream in(kAssets + "compressed/sleeve_meshopt_cc.gltf");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string claim = "{\"byteLength\":17012,\"extensions\"";
  const size_t at = text.find(claim);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, claim.size(), "{\"byteLength\":2000000000,\"extensions\"");
  std::filesystem::copy_file(kAssets + "compressed/sleeve_meshopt_cc.bin", dir / "sleeve_meshopt_cc.bin");
  const std::string path = write_text(dir, "claim.gltf", text);
  Scene scene;
  const std::string error = load_gltf(path, scene).message;
  EXPECT_NE(error.find("EXT_meshopt_compression: the fallback buffers claim 2000000000 bytes"),
            std::string::npos)
      << error;

  // Corrupt compressed bytes: an error naming the view, never a crash.
  std::ifstream bin_in(kAssets + "compressed/sleeve_meshopt_cc.bin", std::ios::binary);
  std::string bin((std::istreambuf_iterator<char>(bin_in)), {});
  for (size_t i = 0; i < 64 && i < bin.size(); ++i) bin[i] = char(0xA5);
  write_text(dir, "sleeve_meshopt_cc.bin", bin);
  std::ifstream again(kAssets + "compressed/sleeve_meshopt_cc.gltf");
  write_text(dir, "corrupt.gltf", std::string((std::istreambuf_iterator<char>(again)), {}));
  const std::string corrupt = load_gltf(dir / "corrupt.gltf", scene).message;
  EXPECT_NE(corrupt.find("EXT_meshopt_compression: the compressed data is malformed"), std::string::npos)
      << corrupt;
}

TEST(GltfExtensions, FolderAndNonGltfInputSayWhatTheyAre) {
  TempFolder dir;
  Scene scene;
  EXPECT_EQ(load_gltf(dir.path.string(), scene).message,
            dir.path.string() + ": is a folder, not a glTF file");
  const std::string text = write_text(dir, "notes.gltf", "these are my notes\n");
  EXPECT_EQ(load_gltf(text, scene).message, text + ": not a glTF file (neither a .glb nor valid JSON)");
  const std::string rig = write_text(dir, "face.rig.json", R"({"version": 1, "mesh": {"file": "face.glb"}})");
  EXPECT_EQ(load_gltf(rig, scene).message.rfind(rig + ": is a wrinkles rig file, not a glTF file", 0), 0u);
  const std::string other = write_text(dir, "other.gltf", R"({"meshes": []})");
  EXPECT_EQ(load_gltf(other, scene).message, other + ": not a glTF file (no \"asset\" object)");
}

}  // namespace
}  // namespace wr::io
