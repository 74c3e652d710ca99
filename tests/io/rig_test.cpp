#include "wrinkles/io/rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../temp_folder.h"

namespace wr::io {
namespace {

struct RigFolder : test::TempFolder {
  RigFolder() {
    for (const char* f :
         {"char.glb", "base.png", "stretch.png", "compress.png", "masks0.png", "a.png", "b.png", "c.png"})
      std::ofstream(*this / f) << "x";
  }
  std::string write(const std::string& json) const {
    std::ofstream(*this / "rig.json") << json;
    return *this / "rig.json";
  }
};

const char* kValid = R"({
  "version": 1,
  "mesh": {"file": "char.glb", "node": "Head"},
  "base_normal_map": "base.png",
  "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
  "masks": ["masks0.png"],
  "regions": [
    {"name": "brow_left", "channel": "r", "weight": {"keys": [[0, 0], [1, 1], [2, -1]], "interpolation": "linear"}},
    {"name": "brow_right", "mask": 0, "channel": "g", "weight": {"morph": {"browUp_R": 1.0, "2": -0.5}}},
    {"name": "chin", "weight": 0.25}
  ],
  "blend": "rnm",
  "green": "directx",
  "dynamic": {"enabled": true, "smoothing": "uniform", "gain_stretch": 0.5, "gain_compress": 2, "bias": "color.g"}
})";

TEST(Rig, LoadsEveryField) {
  RigFolder dir;
  Rig rig;
  ASSERT_EQ(load_rig(dir.write(kValid), rig).message, "");
  EXPECT_EQ(rig.mesh_file, "char.glb");
  EXPECT_EQ(rig.mesh_path, dir / "char.glb");
  EXPECT_EQ(rig.nodes, std::vector<std::string>{"Head"});
  EXPECT_TRUE(rig.signed_form);
  ASSERT_EQ(rig.maps.size(), 2u);
  EXPECT_EQ(rig.maps[0].name, "stretch");
  EXPECT_EQ(rig.regions.size(), 3u);
  EXPECT_EQ(rig.regions[1].channel, 1u);
  EXPECT_EQ(rig.regions[2].channel, 2u);  // default: region i takes channel i % 4
  EXPECT_EQ(rig.blend, Blend::rnm);
  EXPECT_EQ(rig.green, Green::directx);
  EXPECT_EQ(rig.dynamic.smoothing, Smoothing::uniform);
  EXPECT_FLOAT_EQ(rig.dynamic.gain_compress, 2.0f);
  EXPECT_EQ(rig.dynamic.bias, BiasSource::color_g);
  // Weight sources: a curve, morph coefficients (by name and by index), a constant.
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].weight, 0.5f, {}), 0.5f);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].weight, 1.5f, {}), 0.0f);
  const std::vector<std::string> names = {"browUp_L", "browUp_R", "jawOpen"};
  const std::vector<float> morph_values = {0.9f, 0.6f, 0.4f};
  EXPECT_FLOAT_EQ(evaluate(rig.regions[1].weight, 0, {&names, &morph_values}), 0.6f - 0.5f * 0.4f);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[2].weight, 3, {&names}), 0.25f);
}

TEST(Rig, GeneralFormWithKMaps) {
  RigFolder dir;
  Rig rig;
  ASSERT_EQ(load_rig(dir.write(R"({"version": 1, "mesh": {"file": "char.glb"},
      "maps": [{"name": "raise", "file": "a.png"}, {"name": "frown", "file": "b.png"}, {"name": "squint", "file": "c.png"}],
      "masks": ["masks0.png"],
      "regions": [{"name": "brow", "weights": {"raise": 0.8, "squint": {"keys": [[0, 0], [1, 1]]}}}]})"),
                     rig)
                .message,
            "");
  EXPECT_FALSE(rig.signed_form);
  ASSERT_EQ(rig.regions[0].map_weights.size(), 3u);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].map_weights[0], 0, {}), 0.8f);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].map_weights[1], 0, {}), 0.0f);  // not given: 0
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].map_weights[2], 0.25f, {}), 0.25f);
}

std::string error_of(const RigFolder& dir, const std::string& json) {
  Rig rig;
  return load_rig(dir.write(json), rig).message;
}

TEST(Rig, ProblemsAreReportedWithTheirJsonPath) {
  RigFolder dir;
  const std::string head =
      R"("version": 1, "mesh": {"file": "char.glb"}, "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"}, "masks": ["masks0.png"])";
  const std::string file = dir / "rig.json";
  auto expect = [&](const std::string& body, const std::string& message) {
    EXPECT_EQ(error_of(dir, "{" + head + ", " + body + "}"), file + ": " + message);
  };
  expect(
      R"("regions": [{"name": "a", "weight": 0}, {"name": "b", "weight": 0}, {"name": "c", "weight": 0}, {"name": "d", "channel": "x", "weight": 0}])",
      R"(regions[3].channel: "x" is not one of r, g, b, a)");
  expect(R"("regions": [{"name": "a", "weight": 1.5}])", "regions[0].weight: 1.5 is outside [-1, 1]");
  expect(R"("regions": [{"name": "a", "weight": {"keys": [[0, 0], [0, 1]]}}])",
         "regions[0].weight.keys[1]: key times must increase");
  expect(R"("regions": [{"name": "a", "weight": {"keys": [[0, 0]], "interpolation": "bezier"}}])",
         R"(regions[0].weight.interpolation: "bezier" is not one of step, linear, cubic)");
  expect(R"("regions": [{"name": "a", "mask": 3, "weight": 0}])",
         "regions[0].mask: 3 is out of range (1 masks)");
  expect(R"("regions": [{"name": "a", "mask": 4294967297, "weight": 0}])",
         "regions[0].mask: must be an index into masks (a whole number in [0, 4095])");  // once mask 1
  expect(R"("regions": [{"name": "a", "weight": 0}, {"name": "a", "weight": 0}])",
         R"(regions[1].name: "a" is empty or used twice)");
  expect(R"("regions": [{"name": "a", "chanel": "r", "weight": 0}])",
         "regions[0].chanel: unknown field (allowed: name, mask, channel, weight, weights)");
  expect(R"("regions": [{"name": "a", "weight": 0}], "blend": "overlay")",
         R"(blend: "overlay" is not one of whiteout, rnm, udn, partial-derivative, linear)");
  expect(R"("regions": [{"name": "a", "weight": 0}], "dynamic": {"smoothing": "cubic"})",
         R"(dynamic.smoothing: "cubic" is not one of angle, uniform, none, vertex-index)");
  expect(R"("regions": [])", "regions: must be a non-empty array");
  EXPECT_EQ(error_of(dir, R"({"version": 2})"), file + ": version: 2 is not a supported version (1)");
  EXPECT_EQ(error_of(dir, "[1, 2]"),
            file + ": the file: must be an object, not array");  // once "rig.json: : must be ..."
  EXPECT_EQ(error_of(dir, "{" + head + R"(, "regions": [{"name": "a", "weight": 0, "weight": 1}]})"),
            file + R"(: the key "weight" appears twice in one object (which value was meant?))");
  EXPECT_EQ(
      error_of(dir,
               "{" + head + R"(, "regions": [{"name": "a", "weight": 0}], "blend": "rnm", "blend": "udn"})"),
      file + R"(: the key "blend" appears twice in one object (which value was meant?))");
  EXPECT_EQ(error_of(dir, R"({"version": 4294967297})"),
            file + ": version: 4294967297 is not a supported version (1)");  // once version 1
  EXPECT_EQ(error_of(dir, R"({"version": 1, "mesh": {"file": "nothere.glb"}})"),
            file + R"(: mesh.file: file "nothere.glb" not found)");
  EXPECT_EQ(
      error_of(dir,
               R"({"version": 1, "mesh": {"file": "char.glb"}, "regions": [{"name": "a", "weight": 0}]})"),
      file + ": wrinkle_maps: is required (or maps, for K maps)");
  EXPECT_EQ(error_of(dir, "{ nope"), file + ": not valid JSON (at byte 4)");  // the position nlohmann reports
  Rig rig;
  EXPECT_EQ(load_rig(dir / "missing.json", rig).message,
            dir / "missing.json" + ": cannot open (No such file or directory)");
  std::filesystem::create_directory(dir.path / "folder.json");  // once an uncaught std::ios_base::failure
  EXPECT_EQ(load_rig(dir / "folder.json", rig).message, dir / "folder.json" + ": is a folder, not a file");
}

// Inputs the fuzzer once crashed on (fuzz/regressions/rig): one line, no exception.
TEST(Rig, ErrorCodesSayWhatKindOfFailure) {
  RigFolder dir;
  Rig rig;
  EXPECT_EQ(load_rig(dir / "absent.json", rig).code, Result::file_not_found);
  EXPECT_EQ(load_rig(dir.write(""), rig).code, Result::data_too_short);
  EXPECT_EQ(load_rig(dir.write("{"), rig).code, Result::invalid_data);  // not JSON
  EXPECT_EQ(load_rig(dir.write(R"({"version": 1, "mesh": {"file": "gone.glb"}})"), rig).code,
            Result::file_not_found);
  EXPECT_EQ(load_rig(dir.write(R"({"version": 2})"), rig).code, Result::unsupported);
  EXPECT_EQ(load_rig(dir.write(R"({"version": 1})"), rig).code, Result::invalid_data);  // no mesh
}

TEST(Rig, FuzzRegressionsFailCleanly) {
  size_t files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(WRINKLES_SOURCE_DIR) + "/fuzz/regressions/rig")) {
    ++files;
    Rig rig;
    const std::string error = load_rig(entry.path().string(), rig).message;
    EXPECT_NE(error, "");
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
  EXPECT_GT(files, 0u);
}

TEST(Rig, WritesBackWhatItReads) {
  RigFolder dir;
  Rig a, b;
  ASSERT_EQ(load_rig(dir.write(kValid), a).message, "");
  const std::string text = rig_text(a);
  ASSERT_EQ(load_rig_text(text, "written", dir.path.string(), b).message, "") << text;
  EXPECT_EQ(rig_text(b), text);  // a fixed point
  ASSERT_EQ(b.regions.size(), a.regions.size());
  const std::vector<std::string> names = {"a", "b", "browUp_R"};
  const std::vector<float> morph = {0.1f, 0.2f, 0.7f};
  for (size_t r = 0; r < a.regions.size(); ++r) {
    EXPECT_EQ(b.regions[r].name, a.regions[r].name);
    EXPECT_EQ(b.regions[r].mask, a.regions[r].mask);
    EXPECT_EQ(b.regions[r].channel, a.regions[r].channel);
    for (float t : {-1.0f, 0.0f, 0.4f, 1.0f, 1.7f, 3.0f})
      EXPECT_EQ(evaluate(b.regions[r].weight, t, {&names, &morph}),
                evaluate(a.regions[r].weight, t, {&names, &morph}))
          << r << " at " << t;
  }
  EXPECT_EQ(b.blend, a.blend);
  EXPECT_EQ(b.green, a.green);
  EXPECT_EQ(b.dynamic.smoothing, a.dynamic.smoothing);
  EXPECT_EQ(b.dynamic.bias, a.dynamic.bias);
  EXPECT_EQ(b.base_normal_map, "base.png");  // paths stay as written
}

TEST(Rig, CaptureTakeDrivesRegionsAndWritesBack) {
  RigFolder dir;
  std::ofstream(dir / "take.csv") << "time,browInnerUp,JawOpen\n0,0,0\n1,1,0.5\n";
  const std::string json = R"({"version": 1, "mesh": {"file": "char.glb"},
    "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"}, "masks": ["masks0.png"],
    "capture": {"file": "take.csv", "fps": 60},
    "regions": [{"name": "brow", "weight": {"capture": {"browInnerUp": -1}}},
                {"name": "jaw", "weight": {"capture": {"jawopen": 2, "browInnerUp": 0.5}}}],
    "top_k": 1})";
  Rig rig;
  ASSERT_EQ(load_rig(dir.write(json), rig).message, "");
  EXPECT_EQ(rig.capture.file, "take.csv");
  EXPECT_EQ(rig.capture.fps, 60.0f);
  EXPECT_EQ(rig.top_k, 1u);
  CaptureTake take;
  ASSERT_TRUE(load_capture(rig.capture.path, rig.capture.fps, take));
  const SourceInputs inputs{.take = &take};
  // At 0.5 s: browInnerUp 0.5, jawOpen 0.25. brow = -0.5; jaw = 2 * 0.25 + 0.5 * 0.5 = 0.75.
  EXPECT_FLOAT_EQ(evaluate(rig.regions[0].weight, 0.5f, inputs), -0.5f);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[1].weight, 0.5f, inputs), 0.75f);
  EXPECT_FLOAT_EQ(evaluate(rig.regions[1].weight, 1.0f, inputs), 1.0f);  // 1.25, clamped
  EXPECT_FLOAT_EQ(evaluate(rig.regions[1].weight, 0.5f, {}), 0.0f);      // no take: 0
  Rig back;
  ASSERT_EQ(load_rig_text(rig_text(rig), "written", dir.path.string(), back).message, "") << rig_text(rig);
  EXPECT_EQ(rig_text(back), rig_text(rig));
  EXPECT_FLOAT_EQ(evaluate(back.regions[1].weight, 0.5f, inputs), 0.75f);
}

TEST(Rig, CaptureProblemsAreNamed) {
  RigFolder dir;
  std::ofstream(dir / "take.csv") << "time,jawOpen\n0,0\n";
  const std::string head =
      R"({"version": 1, "mesh": {"file": "char.glb"}, "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"}, )";
  EXPECT_EQ(error_of(dir, head + R"("regions": [{"name": "a", "weight": {"capture": {"jawOpen": 1}}}]})"),
            dir / "rig.json" +
                R"(: regions[0]: takes its weight from a capture take, but the rig has no "capture")");
  EXPECT_EQ(
      error_of(
          dir,
          head +
              R"("capture": {"file": "take.csv"}, "regions": [{"name": "a", "weight": {"capture": {"jawOpened": 1}}}]})"),
      dir / "rig.json" +
          ": regions[0].weight.capture.jawOpened: is not an ARKit blendshape (eyeBlinkLeft ... tongueOut)");
  EXPECT_EQ(
      error_of(dir, head + R"("capture": {"file": "gone.csv"}, "regions": [{"name": "a", "weight": 0}]})"),
      dir / "rig.json" + R"(: capture.file: file "gone.csv" not found)");
  EXPECT_EQ(error_of(dir, head + R"("top_k": -2, "regions": [{"name": "a", "weight": 0}]})"),
            dir / "rig.json" + ": top_k: must be a whole number >= 0 (0 = every region)");
}

TEST(Rig, TopKKeepsTheStrongestRegions) {
  // Top-K (beyond the talk): only the K regions of largest |weight| contribute; ties go to the lower index.
  RigFolder dir;
  Rig rig;
  ASSERT_EQ(load_rig(dir.write(R"({"version": 1, "mesh": {"file": "char.glb"},
    "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"}, "masks": ["masks0.png"],
    "regions": [{"name": "a", "weight": 0.3}, {"name": "b", "weight": -0.9}, {"name": "c", "weight": 0.6},
                {"name": "d", "weight": -0.6}]})"),
                     rig)
                .message,
            "");
  // Columns: stretch, compress. All four: a (0, .3), b (.9, 0), c (0, .6), d (.6, 0).
  const std::vector<float> all = map_weights_at(rig, 0, {}, 0);
  const std::vector<float> expected_all = {0, 0.3f, 0.9f, 0, 0, 0.6f, 0.6f, 0};
  EXPECT_EQ(all, expected_all);
  // Top 2: b (0.9), then c and d tie at 0.6: c, the lower index.
  const std::vector<float> two = map_weights_at(rig, 0, {}, 2);
  const std::vector<float> expected_two = {0, 0, 0.9f, 0, 0, 0.6f, 0, 0};
  EXPECT_EQ(two, expected_two);
  EXPECT_EQ(map_weights_at(rig, 0, {}, 9), all);  // more than there are: all
}

TEST(Rig, TopKRanksAKMapRegionByItsLargestWeight) {
  RigFolder dir;
  Rig rig;
  ASSERT_EQ(load_rig(dir.write(R"({"version": 1, "mesh": {"file": "char.glb"},
    "maps": [{"name": "a", "file": "a.png"}, {"name": "b", "file": "b.png"}, {"name": "c", "file": "c.png"}],
    "masks": ["masks0.png"],
    "regions": [{"name": "x", "weights": {"a": 0.2, "b": 0.3}}, {"name": "y", "weights": {"c": 0.5}}, {"name": "z", "weights": {"a": 0.4}}]})"),
                     rig)
                .message,
            "");
  const std::vector<float> one = map_weights_at(rig, 0, {}, 1);
  const std::vector<float> expected = {0, 0, 0, 0, 0, 0.5f, 0, 0, 0};  // y (0.5) beats z (0.4) and x (0.3)
  EXPECT_EQ(one, expected);
}

TEST(Rig, ColourAndOcclusionLayersInBothForms) {
  RigFolder dir;
  Rig two, many;
  ASSERT_EQ(
      load_rig(
          dir.write(
              R"({"version": 1, "mesh": {"file": "char.glb"}, "base_color": "a.png", "base_occlusion": "b.png",
    "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"}, "color_maps": {"compress": "c.png"},
    "occlusion_maps": {"stretch": "a.png", "compress": "b.png"}, "regions": [{"name": "r", "weight": 0}]})"),
          two)
          .message,
      "");
  EXPECT_EQ(two.base_color, "a.png");
  EXPECT_EQ(two.base_occlusion, "b.png");
  EXPECT_EQ(two.maps[0].color, "");  // stretch: no colour variant
  EXPECT_EQ(two.maps[1].color, "c.png");
  EXPECT_EQ(two.maps[0].occlusion, "a.png");
  Rig back;
  ASSERT_EQ(load_rig_text(rig_text(two), "written", dir.path.string(), back).message, "");
  EXPECT_EQ(rig_text(back), rig_text(two));
  ASSERT_EQ(load_rig(dir.write(R"({"version": 1, "mesh": {"file": "char.glb"},
    "maps": [{"name": "m", "file": "a.png", "color": "b.png", "occlusion": "c.png"}], "regions": [{"name": "r", "weights": {"m": 1}}]})"),
                     many)
                .message,
            "");
  EXPECT_EQ(many.maps[0].color, "b.png");
  EXPECT_EQ(many.maps[0].occlusion, "c.png");
  EXPECT_EQ(
      error_of(dir, R"({"version": 1, "mesh": {"file": "char.glb"}, "maps": [{"name": "m", "file": "a.png"}],
    "color_maps": {"m": "b.png"}, "regions": [{"name": "r", "weights": {"m": 1}}]})"),
      dir / "rig.json" +
          ": color_maps: is for wrinkle_maps rigs; a maps rig names each map's color and occlusion");
}

TEST(Rig, SaveKeepsABackupOfThePreviousFile) {
  RigFolder dir;
  const std::string path = dir.write(kValid);
  Rig rig;
  ASSERT_EQ(load_rig(path, rig).message, "");
  rig.regions[2].weight.value = -0.5f;
  ASSERT_EQ(save_rig(rig, path).message, "");
  std::ifstream backup(path + ".bak");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(backup), {}), kValid);
  Rig again;
  ASSERT_EQ(load_rig(path, again).message, "");
  EXPECT_EQ(again.regions[2].weight.value, -0.5f);
  // Nothing else is left in the folder: no temporary files.
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    files += e.path().filename().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(files, 0u);
}

TEST(Rig, SetKeyAddsOrReplacesKeysAndTurnsConstantsIntoCurves) {
  WeightSource w;  // constant 0.25
  w.value = 0.25f;
  set_key(w, 1.0f, 0.8f);
  ASSERT_EQ(w.kind, WeightSource::Kind::curve);
  ASSERT_EQ(w.curve.keys.size(), 2u);  // the old value at 0, the new key at 1
  EXPECT_EQ(evaluate(w, 0.0f, {}), 0.25f);
  EXPECT_EQ(evaluate(w, 1.0f, {}), 0.8f);
  set_key(w, 0.5f, -1.5f);  // clamped, inserted in order
  ASSERT_EQ(w.curve.keys.size(), 3u);
  EXPECT_EQ(w.curve.keys[1].time, 0.5f);
  EXPECT_EQ(w.curve.keys[1].value, -1.0f);
  set_key(w, 1.0f, 0.1f);  // replaces the key at that time
  ASSERT_EQ(w.curve.keys.size(), 3u);
  EXPECT_EQ(evaluate(w, 1.0f, {}), 0.1f);
  EXPECT_TRUE(validate(w.curve).ok()) << validate(w.curve).message;
}

TEST(Rig, KeyWithinHalfAFrameReplacesTheNearbyKey) {
  // The viewer, paused at 3.0 s after playing, is at 3.001398 s: keying there with half a frame of
  // snap (1/48 s) replaces the key at 3.0 (which keeps its time) instead of adding a near-duplicate.
  WeightSource w;
  w.kind = WeightSource::Kind::curve;
  w.curve.interpolation = Interpolation::linear;
  w.curve.keys = {{.time = 0.0f, .value = 0.0f}, {.time = 3.0f, .value = 0.6f}};
  set_key(w, 3.001398f, -1.0f, -1.0f, 0.5f / 24);
  ASSERT_EQ(w.curve.keys.size(), 2u);
  EXPECT_EQ(w.curve.keys[1].time, 3.0f);
  EXPECT_EQ(w.curve.keys[1].value, -1.0f);
  set_key(w, 3.05f, 0.5f, -1.0f, 0.5f / 24);  // farther than half a frame: a new key
  EXPECT_EQ(w.curve.keys.size(), 3u);
}

TEST(Rig, SavedNumbersAreTheShortestDecimalsThatReadBack) {
  test::TempFolder dir;
  for (const char* f : {"m.glb", "s.png", "c.png", "m.png"}) std::ofstream(dir / f) << "x";
  Rig rig;
  ASSERT_EQ(
      load_rig_text(
          R"({"version": 1, "mesh": {"file": "m.glb"}, "wrinkle_maps": {"stretch": "s.png", "compress": "c.png"}, "masks": ["m.png"], "regions": [
      {"name": "a", "channel": "r", "weight": 0.3},
      {"name": "b", "channel": "g", "weight": {"keys": [[0.1, 0.7], [1.3, -0.2]]}}],
      "dynamic": {"gain_stretch": 1.1}})",
          "r.json", dir.path.string(), rig)
          .message,
      "");
  const std::string text = rig_text(rig);
  EXPECT_EQ(text.find("0.30000001"), std::string::npos) << text;
  EXPECT_EQ(text.find("1.100000"), std::string::npos) << text;
  for (const char* n : {"0.3", "0.1", "0.7", "1.3", "-0.2", "1.1"})
    EXPECT_NE(text.find(n), std::string::npos) << n << "\n" << text;
  Rig again;
  ASSERT_EQ(load_rig_text(text, "r.json", dir.path.string(), again).message, "");
  EXPECT_EQ(again.regions[0].weight.value, rig.regions[0].weight.value);  // bit for bit
  EXPECT_EQ(again.regions[1].weight.curve.keys[1].time, rig.regions[1].weight.curve.keys[1].time);
}

}  // namespace
// The beyond-the-talk dynamic fields: read, written back, and their problems named.
TEST(Rig, BeyondTheTalkDynamicFields) {
  RigFolder dir;
  const std::string head =
      R"({"version": 1, "mesh": {"file": "char.glb"}, "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
    "masks": ["masks0.png"], "regions": [{"name": "a", "weight": 0}], "dynamic": )";
  Rig rig;
  ASSERT_EQ(
      load_rig_text(
          head +
              R"({"measure": "edge", "iterations": 3, "power": 0.5, "temporal": {"attack": 0.05, "release": 0.4}}})",
          "r.json", dir.path.string(), rig)
          .message,
      "");
  EXPECT_EQ(rig.dynamic.strain.measure, Measure::edge);
  EXPECT_EQ(rig.dynamic.strain.iterations, 3u);
  EXPECT_EQ(rig.dynamic.strain.power, 0.5f);
  EXPECT_EQ(rig.dynamic.strain.attack, 0.05f);
  EXPECT_EQ(rig.dynamic.strain.release, 0.4f);
  Rig back;
  ASSERT_EQ(load_rig_text(rig_text(rig), "written", dir.path.string(), back).message, "") << rig_text(rig);
  EXPECT_EQ(back.dynamic.strain.measure, Measure::edge);
  EXPECT_EQ(back.dynamic.strain.release, 0.4f);
  auto error = [&](const std::string& dynamic) {
    Rig r;
    return load_rig_text(head + dynamic + "}", "r.json", dir.path.string(), r).message;
  };
  EXPECT_EQ(error(R"({"measure": "volume"})"),
            R"(r.json: dynamic.measure: "volume" is not one of area, edge, directional)");
  EXPECT_EQ(error(R"({"iterations": 1.5})"),
            "r.json: dynamic.iterations: must be a whole number in [0, 256]");
  EXPECT_EQ(error(R"({"power": 0})"), "r.json: dynamic.power: must be > 0");
  EXPECT_EQ(error(R"({"temporal": {"attack": -1}})"),
            "r.json: dynamic.temporal.attack: -1 is outside [0, 10000]");
  EXPECT_EQ(error(R"({"temporal": {"hold": 1}})"),
            "r.json: dynamic.temporal.hold: unknown field (allowed: attack, release)");
}

// The beyond-the-talk directional roles in a wrinkle_maps rig: extra maps after stretch and compress, which
// the signed weight does not drive (their animated weight is 0), written back as they were read.
TEST(Rig, DirectionalMapRolesInTheSignedForm) {
  RigFolder dir;
  Rig rig;
  ASSERT_EQ(load_rig_text(R"({"version": 1, "mesh": {"file": "char.glb"},
    "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png", "compress_u": "stretch.png", "stretch_v": "compress.png"},
    "masks": ["masks0.png"], "regions": [{"name": "a", "weight": 0.5}]})",
                          "r.json", dir.path.string(), rig)
                .message,
            "");
  ASSERT_EQ(rig.maps.size(), 4u);
  EXPECT_EQ(rig.maps[2].name, "compress_u");
  EXPECT_EQ(rig.maps[3].name, "stretch_v");
  const std::vector<float> a = map_weights_at(rig, 0, {}, 0);
  EXPECT_EQ(a, (std::vector<float>{0.0f, 0.5f, 0.0f, 0.0f}));  // stretch, compress, compress_u, stretch_v
  Rig back;
  ASSERT_EQ(load_rig_text(rig_text(rig), "written", dir.path.string(), back).message, "");
  ASSERT_EQ(back.maps.size(), 4u);
  EXPECT_EQ(back.maps[2].file, "stretch.png");
  Rig bad;
  EXPECT_EQ(
      load_rig_text(
          R"({"version": 1, "mesh": {"file": "char.glb"}, "wrinkle_maps": {"compress": "compress.png", "compress_u": "stretch.png"},
    "regions": [{"name": "a", "weight": 0}]})",
          "r.json", dir.path.string(), bad)
          .message,
      "r.json: wrinkle_maps.stretch: is required");
}

}  // namespace wr::io
