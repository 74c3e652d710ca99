// Rendering: images have the requested size and are not blank, and turning the wrinkles off changes
// only pixels where some influence is non-zero (compared with tolerances, never byte for byte).
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../temp_folder.h"
#include "gl_fixture.h"
#include "character_gpu.h"
#include "character.h"
#include "wrinkles/composite.h"
#include "wrinkles/strain.h"
#include "wrinkles/io/png.h"

namespace wr::gl::test {
namespace {

using Rendering = GlTest;

// A rig for Blender's sleeve: a base with fine bumps, stretch lines along v, compress folds along u,
// and one region (mask channel r) covering the left half of UV space with weight +0.8 (compress).
std::string write_rig(const std::filesystem::path& dir, float weight) {
  const uint32_t n = 64;
  auto map = [&](const char* name, auto normal) {
    io::Image img;
    img.width = img.height = n;
    img.channels = 3;
    img.bits = 8;
    img.pixels.resize(size_t(n) * n * 3);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        float v[3];
        normal(float(x) / n, float(y) / n, v);
        const float l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (int c = 0; c < 3; ++c)
          img.pixels[(size_t(y) * n + x) * 3 + c] = uint8_t(std::lround((v[c] / l * 0.5f + 0.5f) * 255));
      }
    EXPECT_EQ(io::write_png((dir / name).string(), img.view()).message, "");
  };
  map("base.png", [](float u, float v, float* o) {
    o[0] = 0.08f * std::sin(60 * u);
    o[1] = 0.08f * std::cos(50 * v);
    o[2] = 1;
  });
  map("stretch.png", [](float u, float, float* o) { o[0] = 0.5f * std::sin(80 * u), o[1] = 0, o[2] = 1; });
  map("compress.png", [](float, float v, float* o) { o[0] = 0, o[1] = 0.9f * std::sin(40 * v), o[2] = 1; });
  io::Image mask;
  mask.width = mask.height = n;
  mask.channels = 4;
  mask.bits = 8;
  mask.pixels.assign(size_t(n) * n * 4, 0);
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n / 2; ++x) mask.pixels[(size_t(y) * n + x) * 4] = 255;
  EXPECT_EQ(io::write_png((dir / "mask.png").string(), mask.view()).message, "");
  const std::string rig = (dir / "sleeve.rig.json").string();
  std::ofstream(rig) << R"({"version": 1, "mesh": {"file": ")" << asset("sleeve.glb") << R"("},
    "base_normal_map": "base.png", "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
    "masks": ["mask.png"], "regions": [{"name": "left", "channel": "r", "weight": )"
                     << weight << "}]}";
  return rig;
}

// The rig above loaded and uploaded.
struct RiggedSleeve {
  wr::test::TempFolder dir;
  io::Character c;
  CharacterGpu gpu;
  explicit RiggedSleeve(float weight) {
    std::vector<std::string> warnings;
    EXPECT_EQ(io::load_character(write_rig(dir.path, weight), c, warnings).message, "");
    EXPECT_EQ(gpu.upload(c, c.smoothing).message, "");
  }
};

struct Frame {
  std::vector<uint8_t> rgba;
  uint32_t w = 0, h = 0;
};

Frame draw(Renderer& renderer, io::Character& c, CharacterGpu& gpu, View view, bool animated, bool dynamic,
           WeightPath path, uint32_t w = 160, uint32_t h = 120) {
  io::Pose pose;
  io::evaluate_pose(c.scene, 0, 1.0f, pose);
  gpu.set_pose(c, pose);
  EXPECT_EQ(gpu.update_weights(renderer, {.path = path}).message, "");
  Material m = gpu.material(c, pose, 1.0f);
  m.animated = animated;
  m.dynamic = dynamic;
  DrawDesc desc;
  desc.view = view;
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  expand_bounds(c, pose, lo, hi);
  desc.camera = frame_box(lo, hi, 35, 10);
  RenderTarget target;
  EXPECT_EQ(target.create(w, h, 1).message, "");
  gpu.draw(renderer, c, m, desc, target);
  Frame f;
  f.w = w;
  f.h = h;
  target.read_rgba8(f.rgba);
  return f;
}

TEST_F(Rendering, ImageHasTheSizeAndIsNotBlank) {
  RiggedSleeve s(0.8f);
  io::Character& c = s.c;
  CharacterGpu& gpu = s.gpu;
  for (View view : {View::shaded, View::weights, View::masks, View::seams, View::normals}) {
    const Frame f = draw(*renderer_, c, gpu, view, true, true, WeightPath::compute, 200, 90);
    ASSERT_EQ(f.rgba.size(), size_t(200) * 90 * 4);
    // Not blank: the background colour is the corner pixel; a good share of pixels differ from it.
    size_t object = 0;
    for (size_t i = 0; i < f.rgba.size(); i += 4)
      object += std::abs(int(f.rgba[i]) - f.rgba[0]) + std::abs(int(f.rgba[i + 1]) - f.rgba[1]) +
                    std::abs(int(f.rgba[i + 2]) - f.rgba[2]) >
                12;
    EXPECT_GT(object, size_t(200 * 90 / 50)) << to_string(view);
  }
}

TEST_F(Rendering, WrinklesOffChangesOnlyPixelsWithInfluence) {
  RiggedSleeve s(0.8f);
  io::Character& c = s.c;
  CharacterGpu& gpu = s.gpu;
  for (WeightPath path : {WeightPath::compute, WeightPath::geometry, WeightPath::texture}) {
    const Frame on = draw(*renderer_, c, gpu, View::shaded, true, true, path);
    const Frame off = draw(*renderer_, c, gpu, View::shaded, false, false, path);
    const Frame influence = draw(*renderer_, c, gpu, View::influence, true, true, path);
    size_t changed = 0, changed_without_influence = 0, with_influence = 0;
    for (size_t i = 0; i < on.rgba.size(); i += 4) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(on.rgba[i + k]) - int(off.rgba[i + k])));
      const bool influenced = influence.rgba[i] > 0 || influence.rgba[i + 1] > 0;
      with_influence += influenced;
      if (d > 2) ++changed, changed_without_influence += !influenced;
    }
    EXPECT_EQ(changed_without_influence, 0u) << to_string(path);
    EXPECT_GT(changed, size_t(300)) << to_string(path) << ": the wrinkles must show";
    EXPECT_GT(with_influence, changed / 2) << to_string(path);
  }
}

TEST_F(Rendering, AnimatedRegionAtZeroWeightChangesNothingWithoutDynamic) {
  RiggedSleeve s(0.0f);
  io::Character& c = s.c;
  CharacterGpu& gpu = s.gpu;
  const Frame on = draw(*renderer_, c, gpu, View::shaded, true, false, WeightPath::compute);
  const Frame off = draw(*renderer_, c, gpu, View::shaded, false, false, WeightPath::compute);
  int worst = 0;
  for (size_t i = 0; i < on.rgba.size(); ++i)
    worst = std::max(worst, std::abs(int(on.rgba[i]) - int(off.rgba[i])));
  EXPECT_LE(worst, 1);
}

// A character file (only `nodes`, when given) drawn at `time` with the normals view into a 160 x 120
// image. With `frame`, the camera is first set to frame what is drawn; else `camera` is used as given.
std::vector<uint8_t> draw_character(Renderer& renderer, const std::string& path,
                                    const std::vector<std::string>& nodes, float time, Camera& camera,
                                    bool frame) {
  io::Character c;
  std::vector<std::string> warnings;
  EXPECT_EQ(io::load_character(path, c, warnings, nodes).message, "");
  CharacterGpu gpu;
  EXPECT_EQ(gpu.upload(c, c.smoothing).message, "");
  io::Pose pose;
  io::evaluate_pose(c.scene, 0, time, pose);
  gpu.set_pose(c, pose);
  EXPECT_EQ(gpu.update_weights(renderer, {}).message, "");
  if (frame) {
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    expand_bounds(c, pose, lo, hi);
    camera = frame_box(lo, hi, 0, 0);
  }
  DrawDesc desc;
  desc.view = View::normals;
  desc.camera = camera;
  RenderTarget target;
  EXPECT_EQ(target.create(160, 120, 1).message, "");
  gpu.draw(renderer, c, gpu.material(c, pose, time), desc, target);
  std::vector<uint8_t> rgba;
  target.read_rgba8(rgba);
  return rgba;
}

// Blender's character (assets/blender/make_character.py): every part is drawn where it stands. With
// one camera (framing the whole character), the body alone covers a subset of what all four parts
// cover, and the head, the sleeve and the badge add pixels of their own; the badge, a static mesh on
// the spine bone, is drawn at the chest (inside the body's silhouette box, not at the origin).
TEST_F(Rendering, EveryPartOfACharacterIsDrawnWhereItStands) {
  const std::string path = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb";
  auto covered = [](const Frame& f, size_t i) {
    return std::abs(int(f.rgba[i]) - int(f.rgba[0])) + std::abs(int(f.rgba[i + 2]) - int(f.rgba[2])) > 8;
  };
  Camera camera;
  const Frame all{draw_character(*renderer_, path, {}, 1.04f, camera, true), 160, 120};
  const Frame body{draw_character(*renderer_, path, {"Body"}, 1.04f, camera, false), 160, 120};
  const Frame badge{draw_character(*renderer_, path, {"Badge"}, 1.04f, camera, false), 160, 120};
  size_t n_all = 0, n_body = 0, body_outside = 0, n_badge = 0, badge_outside = 0;
  int badge_x0 = 1 << 30, badge_x1 = -1, body_x0 = 1 << 30, body_x1 = -1;
  for (size_t i = 0; i < all.rgba.size(); i += 4) {
    const int x = int((i / 4) % 160);
    n_all += covered(all, i);
    if (covered(body, i))
      ++n_body, body_outside += !covered(all, i), body_x0 = std::min(body_x0, x),
                                                  body_x1 = std::max(body_x1, x);
    if (covered(badge, i))
      ++n_badge, badge_outside += !covered(all, i), badge_x0 = std::min(badge_x0, x),
                                                    badge_x1 = std::max(badge_x1, x);
  }
  EXPECT_GT(n_body, 300u);
  EXPECT_GT(n_all, n_body + 150) << "head, sleeve and badge add their pixels";
  EXPECT_LT(body_outside, 10u);
  EXPECT_GT(n_badge, 4u);
  EXPECT_LT(badge_outside, 4u);
  EXPECT_GE(badge_x0, body_x0);  // the badge sits on the chest, within the body's columns
  EXPECT_LE(badge_x1, body_x1);
}

// KHR_texture_transform on the sleeve's normal texture (its folds run along v, six to the unit): an
// offset of 1/12 in v moves them half a period, so the sleeve's pixels change and no other part's do
// (the sleeve's pixels: a picture of the sleeve alone with the same camera).
TEST_F(Rendering, TextureTransformMovesTheBaseMapOnItsPartOnly) {
  const std::string source = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb";
  wr::test::TempFolder dir;
  std::ifstream in(source, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  uint32_t json_length;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  nlohmann::json j = nlohmann::json::parse(bytes.substr(20, json_length));
  bool found = false;
  for (auto& m : j["materials"])
    if (m.value("name", "") == "Sleeve") {
      m["normalTexture"]["extensions"]["KHR_texture_transform"] = {{"offset", {0.0, 1.0 / 12}}};
      found = true;
    }
  ASSERT_TRUE(found);
  j["extensionsUsed"].push_back("KHR_texture_transform");
  std::string text = j.dump();
  while (text.size() % 4) text.push_back(' ');
  const std::string bin = bytes.substr(20 + json_length);
  std::string out = bytes.substr(0, 12);
  const uint32_t total = uint32_t(20 + text.size() + bin.size()), length = uint32_t(text.size());
  std::memcpy(out.data() + 8, &total, 4);
  out.append(reinterpret_cast<const char*>(&length), 4).append("JSON").append(text).append(bin);
  const std::string moved = dir / "moved.glb";
  std::ofstream(moved, std::ios::binary) << out;

  Camera camera;
  const std::vector<uint8_t> a = draw_character(*renderer_, source, {}, 0.0f, camera, true);
  const std::vector<uint8_t> b = draw_character(*renderer_, moved, {}, 0.0f, camera, false);
  const std::vector<uint8_t> sleeve = draw_character(*renderer_, source, {"Sleeve"}, 0.0f, camera, false);
  ASSERT_EQ(a.size(), b.size());
  // Where the sleeve is drawn (from a picture of the sleeve alone, one pixel wider for the edges).
  auto on_sleeve = [&](size_t px) {
    const int x = int(px % 160), y = int(px / 160);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = std::clamp(x + dx, 0, 159), v = std::clamp(y + dy, 0, 119);
        const size_t i = 4 * (size_t(v) * 160 + size_t(u));
        if (std::abs(int(sleeve[i]) - int(sleeve[0])) + std::abs(int(sleeve[i + 2]) - int(sleeve[2])) > 8)
          return true;
      }
    return false;
  };
  size_t changed_sleeve = 0, changed_elsewhere = 0;
  for (size_t i = 0; i < a.size(); i += 4) {
    const bool changed = std::abs(int(a[i]) - int(b[i])) + std::abs(int(a[i + 1]) - int(b[i + 1])) > 6;
    if (on_sleeve(i / 4))
      changed_sleeve += changed;
    else
      changed_elsewhere += changed;
  }
  EXPECT_GT(changed_sleeve, 20u);
  EXPECT_EQ(changed_elsewhere, 0u);
}

// The K-map composite on the GPU against the CPU bake (composite.h), texel for texel: a quad that
// fills a 32 x 32 target shows texel (x, y) at pixel (x, y), so the normals view (tangent frame =
// world frame on this quad) must be the bake's output within 1 code of 255. Three maps (one
// two-channel), ten RGBA masks (40 regions) with pseudo-random values, every region weighing every
// map; a strip on the left has no mask, so its texels have no influence at all.
struct KMapRig {
  static constexpr uint32_t n = 32, masks = 10, regions = 40;
  uint32_t maps = 3;
  io::Image base;
  std::vector<io::Image> map_images, mask_images;
  std::vector<float> a;  // R x K: region r's weight of map k at a[r * maps + k]
  uint32_t state = 12345;
  float next() { return float((state = state * 1664525u + 1013904223u) >> 8) / float(1u << 24); }
  io::Image image(uint32_t channels, auto texel) {
    io::Image img;
    img.width = img.height = n;
    img.channels = channels;
    img.bits = 8;
    img.pixels.resize(size_t(n) * n * channels);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) texel(x, y, &img.pixels[(size_t(y) * n + x) * channels]);
    return img;
  }
  io::Image normal_map(uint32_t channels, float fx, float fy) {
    return image(channels, [&](uint32_t x, uint32_t y, uint8_t* o) {
      const float v[3] = {0.6f * std::sin(fx * float(x)), 0.5f * std::cos(fy * float(y)), 1.0f};
      const float l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (uint32_t c = 0; c < channels; ++c) o[c] = uint8_t(std::lround((v[c] / l * 0.5f + 0.5f) * 255));
    });
  }
  explicit KMapRig(uint32_t K = 3) : maps(K) {
    base = normal_map(3, 0.3f, 0.45f);
    map_images = {normal_map(3, 0.9f, 0.1f), normal_map(2, 0.2f, 1.1f), normal_map(3, 0.55f, 0.7f)};
    for (uint32_t k = 3; k < K; ++k)
      map_images.push_back(normal_map(k == 6 ? 2 : 3, 0.15f * float(k), 0.8f - 0.07f * float(k)));
    for (uint32_t m = 0; m < masks; ++m)
      mask_images.push_back(image(4, [&](uint32_t x, uint32_t, uint8_t* o) {
        for (int c = 0; c < 4; ++c) o[c] = x < 4 ? 0 : uint8_t(next() * 255.0f);
      }));
    for (uint32_t i = 0; i < regions * maps; ++i) a.push_back(next() * 0.05f);
  }
  // The GPU side: the maps and masks as array textures, every weight in the material, no dynamic
  // weights (their maps: none).
  Texture map_texture, mask_texture;
  Material material() {
    std::vector<const io::Image*> layers;
    std::vector<ImageView> views;
    for (const io::Image& m : map_images) layers.push_back(&m);
    EXPECT_EQ(map_texture.upload_normal_maps(view_pointers(layers, views)).message, "");
    layers.clear();
    for (const io::Image& m : mask_images) layers.push_back(&m);
    EXPECT_EQ(mask_texture.upload_masks(view_pointers(layers, views)).message, "");
    Material m;
    m.maps = &map_texture;
    m.masks = &mask_texture;
    m.map_count = maps;
    m.mask_count = masks;
    m.stretch_map = m.compress_map = WR_MAX_MAPS;
    for (uint32_t r = 0; r < regions; ++r)
      for (uint32_t k = 0; k < maps; ++k) m.set_weight(r, k, a[r * maps + k]);
    m.dynamic = false;
    return m;
  }
  std::vector<ImageView> views(const std::vector<io::Image>& images) const {
    std::vector<ImageView> out;
    for (const io::Image& m : images) out.push_back(m.view());
    return out;
  }
};

// The quad drawn with `m` into an n x n target, read back as RGBA.
std::vector<uint8_t> draw_quad(Renderer& renderer, Quad& quad, const Material& m, View view, uint32_t n) {
  DrawDesc d;
  d.view = view;
  d.camera = Quad::filling_camera();
  RenderTarget target;
  EXPECT_EQ(target.create(n, n, 1).message, "");
  renderer.draw(quad.mesh, m, d, target);
  std::vector<uint8_t> rgba;
  target.read_rgba8(rgba);
  return rgba;
}

TEST_F(Rendering, KMapsAndFortyRegionsMatchTheCpuBakeTexelForTexel) {
  Quad quad;
  EXPECT_EQ(renderer_->update_weights(quad.mesh, {}).message,
            "");                     // the deformation pass: the draw reads its output
  for (const uint32_t K : {3u, 8u})  // MetaHuman's three; the most the renderer takes
    for (const Blend blend : {Blend::whiteout, Blend::rnm, Blend::linear}) {
      SCOPED_TRACE(std::to_string(K) + " maps");
      KMapRig rig(K);
      Material m = rig.material();
      EXPECT_EQ(rig.map_texture.layers(), K);
      EXPECT_EQ(rig.map_texture.two_channel_layers(), K == 8 ? 0b1000010u : 0b10u);  // maps 1 and 6
      Texture base;
      ASSERT_EQ(base.upload_normal_map(rig.base.view()).message, "");
      m.base = &base;
      // The independent path: the CPU bake of the same images and weights.
      const std::vector<ImageView> map_views = rig.views(rig.map_images),
                                   mask_views = rig.views(rig.mask_images);
      std::vector<uint8_t> baked(size_t(rig.n) * rig.n * 3);
      const OutputImage out{baked.data(), rig.n, rig.n, 3, 8, 0};
      const CompositeDesc desc{.base = rig.base.view(),
                               .maps = map_views,
                               .masks = mask_views,
                               .map_weights = rig.a,
                               .blend = blend};
      ASSERT_TRUE(validate(desc, out).ok());
      composite(out, desc);
      m.blend = blend;
      const std::vector<uint8_t> rgba = draw_quad(*renderer_, quad, m, View::normals, rig.n);
      int worst = 0;
      for (size_t t = 0; t < size_t(rig.n) * rig.n; ++t)
        for (size_t c = 0; c < 3; ++c)
          worst = std::max(worst, std::abs(int(rgba[4 * t + c]) - int(baked[3 * t + c])));
      EXPECT_LE(worst, 1) << to_string(blend);
      // The test can fail: the maps move the result far from the base (one map or mask fewer on the
      // GPU differs by 25 to 57 codes).
      size_t changed = 0;
      for (size_t t = 0; t < size_t(rig.n) * rig.n; ++t)
        changed += std::abs(int(baked[3 * t]) - int(rig.base.pixels[3 * t])) > 8;
      EXPECT_GT(changed, size_t(rig.n) * rig.n / 4) << to_string(blend);
      // The influence view shows these maps (neither stretch nor compress) in blue, where they act.
      const std::vector<uint8_t> influence = draw_quad(*renderer_, quad, m, View::influence, rig.n);
      size_t blue = 0, red_or_green = 0;
      for (size_t t = 0; t < size_t(rig.n) * rig.n; ++t) {
        blue += influence[4 * t + 2] > 8;
        red_or_green += influence[4 * t] + influence[4 * t + 1] > 0;
      }
      EXPECT_GT(blue, size_t(rig.n) * rig.n / 4);
      EXPECT_EQ(red_or_green, 0u);
    }
}

// The colour and occlusion layers on the GPU against the bake's composite_layer, texel for texel
// (the color and occlusion views write the stored values): maps 0 and 2 have a colour variant, map 1
// an occlusion one.
TEST_F(Rendering, ColourAndOcclusionLayersMatchTheCpuBakeTexelForTexel) {
  KMapRig rig;
  auto ramp = [&](uint32_t channels, uint8_t r, uint8_t g, uint8_t b) {
    return rig.image(channels, [&](uint32_t x, uint32_t y, uint8_t* o) {
      const uint8_t v[3] = {uint8_t(r + x), uint8_t(g + y), b};
      for (uint32_t c = 0; c < channels; ++c) o[c] = v[c];
    });
  };
  const io::Image color_base = ramp(3, 150, 100, 90), red = ramp(3, 220, 40, 50),
                  pale = ramp(3, 200, 190, 180);
  const io::Image occlusion_base = ramp(1, 200, 0, 0), dark = ramp(1, 30, 0, 0);
  Material m = rig.material();
  Texture color_layers, occlusion_layers;
  const io::Image* colors[] = {&color_base, &red, nullptr, &pale};
  std::vector<ImageView> views;
  ASSERT_EQ(color_layers.upload_layers(view_pointers(colors, views)).message, "");
  const io::Image* occlusions[] = {&occlusion_base, nullptr, &dark};
  ASSERT_EQ(occlusion_layers.upload_layers(view_pointers(occlusions, views)).message, "");
  m.color_layers = &color_layers;
  m.color_variants = 0b101;
  m.occlusion_layers = &occlusion_layers;
  m.occlusion_variants = 0b010;
  Quad quad;
  EXPECT_EQ(renderer_->update_weights(quad.mesh, {}).message, "");
  const std::vector<ImageView> mask_views = rig.views(rig.mask_images);
  struct Case {
    View view;
    const io::Image& base;
    std::vector<ImageView> variants;
  };
  for (const Case& c : {Case{View::color, color_base, {red.view(), ImageView{}, pale.view()}},
                        Case{View::occlusion, occlusion_base, {ImageView{}, dark.view(), ImageView{}}}}) {
    const size_t C = c.base.channels;
    std::vector<uint8_t> baked(size_t(rig.n) * rig.n * C);
    const OutputImage out{baked.data(), rig.n, rig.n, uint32_t(C), 8, 0};
    const LayerDesc desc{c.base.view(), c.variants, mask_views, rig.a};
    ASSERT_TRUE(validate_layer(desc, out).ok());
    composite_layer(out, desc);
    m.layers = true;
    std::vector<uint8_t> rgba = draw_quad(*renderer_, quad, m, c.view, rig.n);
    int worst = 0;
    size_t changed = 0;
    for (size_t t = 0; t < size_t(rig.n) * rig.n; ++t)
      for (size_t ch = 0; ch < C; ++ch) {
        worst = std::max(worst, std::abs(int(rgba[4 * t + ch]) - int(baked[C * t + ch])));
        changed += std::abs(int(baked[C * t + ch]) - int(c.base.pixels[C * t + ch])) > 4;
      }
    EXPECT_LE(worst, 1) << to_string(c.view);
    EXPECT_GT(changed, size_t(rig.n) * rig.n / 4) << to_string(c.view);
    // Layers off: the colour view shows the material's plain albedo (uniform), the occlusion view 1.
    m.layers = false;
    rgba = draw_quad(*renderer_, quad, m, c.view, rig.n);
    const int want = c.view == View::occlusion
                         ? 255
                         : int(std::lround(255 * (1.055 * std::pow(double(m.albedo[0]), 1 / 2.4) - 0.055)));
    for (size_t t = 0; t < size_t(rig.n) * rig.n; ++t)
      ASSERT_NEAR(int(rgba[4 * t]), want, 1) << to_string(c.view) << " texel " << t;
  }
}

// The beyond-the-talk directional roles in shading: on Blender's sleeve at its bend with the directional
// measure, the influence view's compress channel is saturate(max(s_u, 0) + max(s_v, 0)) while
// compress_u and compress_v fall back to the compress map; giving compress_u its own map takes s_u's
// share out of the compress map's influence, so the channel can only drop, and does where s_u > 0.
TEST_F(Rendering, DirectionalRolesTakeTheirShareOffTheCompressMap) {
  Instance inst;
  inst.load(asset("sleeve.glb"));
  const std::vector<float> uvs = io::instance_uvs(inst.scene, inst.mesh);
  StrainTopology strain;
  ASSERT_TRUE(
      build_strain(strain, inst.topology, inst.mesh.rest.data(), 0, uvs.data(), Measure::directional).ok());
  ASSERT_EQ(inst.gpu.upload_strain(strain).message, "");
  io::Pose pose;
  inst.pose(0, 1.0f, pose);
  EXPECT_EQ(renderer_->update_weights(inst.gpu, {.strain = {.measure = Measure::directional}}).message, "");
  std::vector<float> w;
  renderer_->read_vertex_weights(inst.gpu, w);
  ASSERT_EQ(w.size(), 2 * inst.mesh.vertex_count());
  float most_u = 0;
  for (size_t v = 0; v < inst.mesh.vertex_count(); ++v) most_u = std::max(most_u, w[2 * v]);
  ASSERT_GT(most_u, 0.05f) << "the bend compresses along u somewhere";
  auto influence = [&](uint32_t compress_u) {
    Material m;
    m.animated = false;
    m.compress_u_map = compress_u;
    DrawDesc d;
    d.view = View::influence;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(inst.scene, inst.node, pose, per_primitive);
    for (const auto& p : per_primitive)
      for (size_t i = 0; i + 2 < p.size(); i += 3)
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], p[i + size_t(k)]);
          hi[k] = std::max(hi[k], p[i + size_t(k)]);
        }
    d.camera = frame_box(lo, hi, 35, 10);
    RenderTarget target;
    EXPECT_EQ(target.create(160, 120, 1).message, "");
    renderer_->draw(inst.gpu, m, d, target);
    std::vector<uint8_t> rgba;
    target.read_rgba8(rgba);
    return rgba;
  };
  const std::vector<uint8_t> fallback = influence(WR_MAX_MAPS), own = influence(2);
  size_t dropped = 0, rose = 0;
  for (size_t i = 0; i < fallback.size(); i += 4) {
    dropped += own[i + 1] + 2 < fallback[i + 1];
    rose += own[i + 1] > fallback[i + 1] + 1;
  }
  EXPECT_GT(dropped, 50u);
  EXPECT_EQ(rose, 0u);
}

}  // namespace
}  // namespace wr::gl::test
