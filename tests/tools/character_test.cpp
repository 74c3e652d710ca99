// A real character end to end: assets/blender/character.glb, made by Blender 3.4's
// exporter from assets/blender/make_character.py (three skinned parts on one centimetre-scale
// armature, a head with a shape key, a static badge on a bone, JPEG textures, a sliver), and its
// Draco and meshopt copies (assets/compressed/make_assets.sh).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "../temp_folder.h"
#include "cli_run.h"
#include "character.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/gltf_write.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/png.h"
#include "wrinkles/procedural.h"

namespace wr::io {
namespace {

using test::TempFolder;

const std::string kCharacter = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb";
const std::string kCompressed = std::string(WRINKLES_SOURCE_DIR) + "/assets/compressed/";

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::string& args, const TempFolder& dir) {
  const std::string err_file = dir / "stderr.txt";
  FILE* pipe = popen((std::string(WRINKLES_CLI) + " " + args + " 2>" + err_file).c_str(), "r");
  CliRun r{-1, "", ""};
  if (!pipe) return r;
  std::array<char, 4096> buf;
  for (size_t got; (got = fread(buf.data(), 1, buf.size(), pipe)) > 0;) r.out.append(buf.data(), got);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream e(err_file);
  r.err.assign((std::istreambuf_iterator<char>(e)), {});
  return r;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// node -> (vertex in concatenated order -> weight), from `wrinkles weights` CSV.
std::map<int, std::vector<float>> weights_csv(const std::string& csv) {
  std::map<int, std::vector<float>> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "node,primitive,vertex,weight");
  while (std::getline(in, line)) {
    int node = 0, primitive = 0, vertex = 0;
    float w = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%d,%d,%d,%f", &node, &primitive, &vertex, &w), 4) << line;
    out[node].push_back(w);
  }
  return out;
}

// The temporal simulation's one grid (io::simulation_steps): frames stepped one after another visit
// the multiples k * step of the whole run and each frame's own time, so a frame on the grid is reached
// through exactly the times `weights --time` visits for it (simulation_times); worked out by hand for
// step 0.25 and frames 0, 0.5, 1, 1.1.
TEST(Character, FramesSteppedInTurnVisitTheGridOfTheWholeRun) {
  using V = std::vector<float>;
  EXPECT_EQ(io::simulation_times(1.1f, 0.25f, true), (V{0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 1.1f}));
  EXPECT_EQ(io::simulation_times(1.1f, 0.25f, false), (V{1.1f}));
  EXPECT_EQ(io::simulation_steps(-1.0f, 0.0f, 0.25f), (V{0.0f}));
  EXPECT_EQ(io::simulation_steps(0.0f, 0.5f, 0.25f), (V{0.25f, 0.5f}));
  EXPECT_EQ(io::simulation_steps(0.5f, 1.0f, 0.25f), (V{0.75f, 1.0f}));
  EXPECT_EQ(io::simulation_steps(1.0f, 1.1f, 0.25f), (V{1.1f}));
  EXPECT_EQ(io::simulation_steps(1.1f, 1.6f, 0.25f), (V{1.25f, 1.5f, 1.6f}));  // off the grid: back on it
  // Chained over frames on the grid: exactly simulation_times of the last frame, for a step that is
  // not a binary fraction (1/60 s) over 2 s of 1/30 s frames.
  const float step = 1.0f / 60.0f;
  V chained;
  float previous = -1.0f;
  for (int f = 0; f <= 60; ++f) {
    const float t = float(double(2 * f) * double(step));  // the grid's own rounding of the frame's time
    for (float s : io::simulation_steps(previous, t, step)) chained.push_back(s);
    previous = t;
  }
  EXPECT_EQ(chained, io::simulation_times(previous, step, true));
}

TEST(Character, EveryNodeIsAPartAndTheJpegNormalMapIsRead) {
  Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(load_character(kCharacter, c, warnings).message, "");
  for (const std::string& w : warnings) ADD_FAILURE() << "unexpected warning: " << w;
  ASSERT_EQ(c.parts.size(), 4u);
  std::map<std::string, const CharacterPart*> by_name;
  for (const CharacterPart& p : c.parts) by_name[c.scene.nodes[size_t(p.node)].name] = &p;
  ASSERT_EQ(by_name.size(), 4u);
  EXPECT_FALSE(by_name["Badge"]->deformed);  // static, on a bone
  for (const char* name : {"Body", "Head", "Sleeve"}) EXPECT_TRUE(by_name[name]->deformed) << name;
  // The sleeve's normal texture is a JPEG (image/jpeg in the file), decoded to 64 x 64 RGB.
  const CharacterPart& sleeve = *by_name["Sleeve"];
  ASSERT_GE(sleeve.base, 0);
  const Image& normal = c.bases[size_t(sleeve.base)];
  EXPECT_EQ(normal.width, 64u);
  EXPECT_EQ(normal.height, 64u);
  EXPECT_EQ(normal.bits, 8u);
  EXPECT_EQ(c.scene.images.at(0).mime_type, "image/jpeg");
  EXPECT_EQ(by_name["Body"]->base, -1);  // the body has a colour texture, no normal map: flat
  // Base colours: the body's JPEG texture, the head's and sleeve's factors; the badge has no material.
  ASSERT_GE(by_name["Body"]->color, 0);
  EXPECT_EQ(c.colors[size_t(by_name["Body"]->color)].width, 64u);
  EXPECT_TRUE(by_name["Head"]->has_material);
  EXPECT_NEAR(by_name["Head"]->base_color[0], 0.8f, 1e-6);
  EXPECT_NEAR(by_name["Head"]->base_color[1], 0.52f, 1e-6);
  EXPECT_EQ(by_name["Head"]->color, -1);
  EXPECT_FALSE(by_name["Badge"]->has_material);

  // --node keeps only what is named; a wrong name lists the mesh nodes.
  ASSERT_EQ(load_character(kCharacter, c, warnings, {"Head", "8"}).message, "");
  ASSERT_EQ(c.parts.size(), 2u);
  EXPECT_EQ(c.scene.nodes[size_t(c.parts[0].node)].name, "Head");
  EXPECT_EQ(c.parts[1].node, 8);
  const std::string error = load_character(kCharacter, c, warnings, {"Tail"}).message;
  EXPECT_NE(
      error.find(
          "--node Tail: no mesh node named or numbered so (mesh nodes: \"Badge\", \"Body\", \"Head\", \"Sleeve\")"),
      std::string::npos)
      << error;
}

TEST(Character, WeightsOfEveryDeformedNodeAtRestBentAndFrowning) {
  TempFolder dir;
  const CliRun rest = run("weights " + kCharacter + " --time 0", dir);
  ASSERT_EQ(rest.code, 0) << rest.err;
  const auto w0 = weights_csv(rest.out);
  ASSERT_EQ(w0.size(), 3u);  // Body, Head, Sleeve; not the static badge
  for (const auto& [node, w] : w0)
    for (float x : w) ASSERT_LT(std::fabs(x), 1e-4f) << "node " << node << " at rest";

  const CliRun bent = run("weights " + kCharacter + " --time 1.04", dir);
  ASSERT_EQ(bent.code, 0) << bent.err;
  const auto w1 = weights_csv(bent.out);
  Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(load_character(kCharacter, c, warnings).message, "");
  for (const CharacterPart& part : c.parts) {
    if (!part.deformed) continue;
    const std::string name = c.scene.nodes[size_t(part.node)].name;
    const std::vector<float>& w = w1.at(part.node);
    ASSERT_EQ(w.size(), part.mesh.vertex_count()) << name;
    const float top = *std::max_element(w.begin(), w.end()), bottom = *std::min_element(w.begin(), w.end());
    // The elbow bends 100 degrees: its inner side compresses, its outer side stretches; the frown
    // squeezes the head's upper half to 0.6 of its height (compress); the spine leans 15 degrees.
    if (name == "Sleeve") {
      EXPECT_GT(top, 0.2f);
      EXPECT_LT(bottom, -0.1f);
    }
    if (name == "Head") {
      EXPECT_GT(top, 0.1f);
    }
    if (name == "Body") {
      EXPECT_GT(top, 0.02f);
    }
    // The sliver's apex is used by the sliver alone: ill-conditioned, it contributes nothing, so the
    // apex keeps exactly 0 (before the rule it flickered with the rounding of its 1e-6 m height).
    if (name == "Body") {
      Topology t;
      ASSERT_TRUE(build_topology(t, part.mesh.indices, part.mesh.rest.data(), part.mesh.vertex_count(), 0));
      ASSERT_EQ(t.ill_conditioned_face_count(), 1u);
      // The CSV's rows are in the file's order; file_row[v] is instance vertex v's row.
      const std::vector<uint32_t> order = file_order(c.scene, part.mesh);
      std::vector<uint32_t> file_row(order.size());
      for (uint32_t k = 0; k < order.size(); ++k) file_row[order[k]] = k;
      size_t apexes = 0;
      // The apex is the one point all of whose corners are the sliver's (the exporter also split the
      // sliver's other two corners off for their UVs, but those share points with the tube).
      for (size_t v = 0; v < part.mesh.vertex_count(); ++v) {
        const uint32_t p = t.point_ids()[v];
        bool only_slivers = true;
        for (uint32_t k = t.point_corner_offsets()[p]; k < t.point_corner_offsets()[p + 1]; ++k)
          only_slivers &= t.rest_areas()[t.point_corners()[k] / 3] == 0.0f;
        if (!only_slivers) continue;
        ++apexes;
        EXPECT_EQ(w[file_row[v]], 0.0f) << "apex vertex " << v;
      }
      EXPECT_EQ(apexes, 1u);
    }
  }
  // inspect says so.
  const CliRun inspect = run("inspect " + kCharacter, dir);
  EXPECT_NE(inspect.out.find("0 degenerate and 1 sliver triangles"), std::string::npos) << inspect.out;
}

TEST(Character, CompressedCopiesGiveTheSameWrinkles) {
  // gltfpack -c -noq (meshopt on float positions; gltfpack still resamples the animation and keeps
  // rotations to 12 bits) and draco_transcoder (11-bit positions over the character's box, about
  // 1 mm; the copy without the shape key). Vertex orders differ, so each deformed node's strongest
  // compression and stretch at full bend are compared: meshopt within 0.01, Draco within 0.03 (1 mm
  // on faces of 3 to 5 cm moves an area by a few per cent). The head without its shape key stays put.
  TempFolder dir;
  const CliRun plain_run = run("weights " + kCharacter + " --time 1.04", dir);
  ASSERT_EQ(plain_run.code, 0) << plain_run.err;
  const auto plain = weights_csv(plain_run.out);
  auto extremes = [](const std::vector<float>& v) {
    return std::make_pair(*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
  };
  // Nodes by what they are: the copies number (and gltfpack unnames) their nodes differently, so a
  // copy's node is the reference node whose rest-pose centroid (mesh space, metres) is nearest.
  io::Scene ref_scene;
  ASSERT_EQ(io::load_gltf(kCharacter, ref_scene).message, "");
  auto centroid = [](const io::Scene& scene, int node) {
    std::vector<std::string> warnings;
    const io::InstanceMesh inst = io::make_instance_mesh(scene, node, io::BiasSource::attribute, warnings);
    std::array<double, 3> c{0, 0, 0};
    for (size_t v = 0; v < inst.vertex_count(); ++v)
      for (size_t k = 0; k < 3; ++k) c[k] += inst.rest[3 * v + k] / double(inst.vertex_count());
    return c;
  };
  auto named = [&](const std::string& file, const std::map<int, std::vector<float>>& w) {
    io::Scene scene;
    EXPECT_EQ(io::load_gltf(file, scene).message, "");
    std::map<std::string, std::pair<float, float>> out;
    for (const auto& [node, v] : w) {
      const std::array<double, 3> c = centroid(scene, node);
      std::string best;
      double best_d = 1e30;
      for (const auto& [ref_node, ref_v] : plain) {
        const std::array<double, 3> r = centroid(ref_scene, ref_node);
        const double d = std::hypot(c[0] - r[0], c[1] - r[1], c[2] - r[2]);
        if (d < best_d) {
          best_d = d;
          best = ref_scene.nodes[size_t(ref_node)].name;
        }
      }
      EXPECT_LT(best_d, 0.01) << file << " node " << node;
      out[best] = extremes(v);
    }
    return out;
  };
  const auto reference = named(kCharacter, plain);
  ASSERT_EQ(reference.size(), 3u);
  const CliRun meshopt = run("weights " + kCompressed + "character_meshopt.glb --time 1.04", dir);
  ASSERT_EQ(meshopt.code, 0) << meshopt.err;
  const auto m = named(kCompressed + "character_meshopt.glb", weights_csv(meshopt.out));
  for (const auto& [name, lo_hi] : reference) {
    ASSERT_TRUE(m.count(name)) << name;
    EXPECT_NEAR(m.at(name).first, lo_hi.first, 0.01) << "meshopt " << name;
    EXPECT_NEAR(m.at(name).second, lo_hi.second, 0.01) << "meshopt " << name;
  }
  const CliRun draco = run("weights " + kCompressed + "character_draco.glb --time 1.04", dir);
  ASSERT_EQ(draco.code, 0) << draco.err;
  EXPECT_NE(draco.err.find("animates morph weights of a node without morph targets; channel skipped"),
            std::string::npos);
  const auto d = named(kCompressed + "character_draco.glb", weights_csv(draco.out));
  for (const char* name : {"Body", "Sleeve"}) {
    ASSERT_TRUE(d.count(name)) << name;
    EXPECT_NEAR(d.at(name).first, reference.at(name).first, 0.03) << "draco " << name;
    EXPECT_NEAR(d.at(name).second, reference.at(name).second, 0.03) << "draco " << name;
  }
  EXPECT_LT(std::fabs(d.at("Head").second), 1e-3f);
}

TEST(Character, RenderSaysWhatItDrew) {
  TempFolder dir;
  for (const auto& [args, what] : {std::pair<std::string, std::string>{"", "4 nodes, 3 deformed"},
                                   {"--node Body", "1 node, 1 deformed"},
                                   {"--node Badge --node Head", "2 nodes, 1 deformed"}}) {
    const std::string out = dir / "r.png";
    const CliRun r =
        run("render " + kCharacter + " --time 1.04 --size 96x64 --samples 1 --out " + out + " " + args, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.rfind("wrinkles render: wrote " + out + " (96x64, " + what + ", compute path, ", 0), 0u)
        << r.out;
  }
  const CliRun bad = run("render " + kCharacter + " --node Tail --out " + dir / "x.png", dir);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--node Tail: no mesh node named or numbered so"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Character, OutputsAndLimitsAreCheckedBeforeRendering) {
  // One table of bad command lines: each is exit 2 with one line, and writes nothing.
  TempFolder dir;
  const std::string f = " " + kCharacter + " ";
  const struct {
    std::string args, message;
  } bad[] = {
      {"render" + f + "--frames 0:2 --out " + dir / "f9.png",
       "--frames writes one PNG per frame into a folder; --out " + dir / "f9.png" + " names an image"},
      {"render" + f + "--out " + dir / "a.tga",
       "--out " + dir / "a.tga" + ": the name must end in .png, .jpg or .jpeg"},
      {"render" + f + "--time -1 --out " + dir / "a.png", "--time must be a number in [0, 1e+06], got '-1'"},
      {"render" + f + "--size 8x8 --out " + dir / "a.png",
       "--size must be WxH with each side in 16..16384, got '8x8'"},
      {"weights" + f + "--time -0.5", "--time must be a number in [0, 1e+06], got '-0.5'"},
      {"view" + f + "--time -1", "--time must be a number in [0, 1e+06], got '-1'"},
      {"demo --size 20000x10 --out " + dir / "d",
       "--size must be WxH with each side in 16..16384, got '20000x10'"},
  };
  for (const auto& b : bad) {
    const CliRun r = run(b.args, dir);
    EXPECT_EQ(r.code, 2) << b.args;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    files += e.path().filename() != "stderr.txt";
  EXPECT_EQ(files, 0u);
  // What the extension says is what is written: .jpg is a JPEG (FF D8 FF), .png a PNG; a folder
  // given with a trailing slash prints no double slash.
  ASSERT_EQ(run("render" + f + "--size 64x48 --out " + dir / "a.jpg", dir).code, 0);
  EXPECT_EQ(read_text(dir / "a.jpg").substr(0, 3), "\xFF\xD8\xFF");
  Image img;
  EXPECT_EQ(read_image(dir / "a.jpg", img).message, "");
  EXPECT_EQ(img.width, 64u);
  const CliRun seq = run("render" + f + "--size 64x48 --frames 0:1 --out " + dir / "seq/", dir);
  ASSERT_EQ(seq.code, 0) << seq.err;
  EXPECT_EQ(seq.out.find("//"), std::string::npos) << seq.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "seq/frame_0001.png"));
}

TEST(Character, InterruptedSequenceKeepsItsCompleteFramesAndSaysSo) {
  // SIGINT once the third frame is there: exit 130, one line saying how many frames were written,
  // each of them a whole PNG, no temporary files. A sequence past the animation's end warns first.
  // The run is bounded (2,000 frames, about a minute here) in case the signal were lost; the handler
  // is installed first thing, so one sent during loading is kept too.
  TempFolder dir;
  const std::string out = dir / "frames";
  const wr::test::Background run(std::string(WRINKLES_CLI) + " render " + kCharacter +
                                 " --frames 0:1999 --size 64x48 --samples 1 --out " + out + " 2>" +
                                 dir / "err.txt");
  ASSERT_TRUE(run.wait_for(std::filesystem::path(out) / "frame_0002.png"));
  EXPECT_EQ(run.stop(SIGINT), 130);
  const std::string err = read_text(dir / "err.txt");
  EXPECT_NE(err.find("warning: frames after 1.042 s (frame 25 at 24 fps) are past the end of the animation"),
            std::string::npos)
      << err;
  const size_t at = err.find("wrinkles render: interrupted after ");
  ASSERT_NE(at, std::string::npos) << err;
  size_t written = 0;
  ASSERT_EQ(std::sscanf(err.c_str() + at, "wrinkles render: interrupted after %zu of 2000 frames", &written),
            1)
      << err;
  size_t pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    ASSERT_EQ(e.path().extension(), ".png") << e.path();
    Image img;
    ASSERT_EQ(read_png(e.path().string(), img).message, "") << e.path();
    ++pngs;
  }
  EXPECT_EQ(pngs, written);
  EXPECT_GT(written, 0u);
}

TEST(Character, PartsAreShadedWithTheirBaseColours) {
  // The body's texture is red-brown (R 0.45-0.65, G 0.35, B 0.3), the sleeve's factor blue
  // (0.22, 0.3, 0.5): the mean colour of each part's pixels leans that way (less than the linear
  // ratios: the sRGB encoding, the tone curve and the white specular compress them; measured 1.28
  // for the sleeve's blue over red, 1.7 for the body's red over green; WRINKLES_TEST_VERBOSE=1 prints them).
  TempFolder dir;
  auto mean = [&](const std::string& node) {
    const std::string out = dir / "c.png";
    EXPECT_EQ(
        run("render " + kCharacter + " --time 0 --size 160x120 --samples 1 --node " + node + " --out " + out,
            dir)
            .code,
        0);
    Image img;
    EXPECT_EQ(read_png(out, img).message, "");
    std::array<double, 3> sum{0, 0, 0};
    size_t n = 0;
    for (size_t i = 0; i + 3 < img.pixels.size(); i += 4) {
      if (std::abs(int(img.pixels[i]) - int(img.pixels[0])) +
              std::abs(int(img.pixels[i + 2]) - int(img.pixels[2])) <=
          8)
        continue;
      for (int k = 0; k < 3; ++k) sum[size_t(k)] += img.pixels[i + size_t(k)];
      ++n;
    }
    EXPECT_GT(n, 100u) << node;
    return sum;
  };
  const auto body = mean("Body"), sleeve = mean("Sleeve");
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("body red / green %.3f, sleeve blue / red %.3f\n", body[0] / body[1], sleeve[2] / sleeve[0]);
  EXPECT_GT(body[0], 1.3 * body[1]);
  EXPECT_GT(sleeve[2], 1.15 * sleeve[0]);
}

// Pixels of two same-sized RGBA images more than `codes` apart in some channel.
size_t pixels_apart(const Image& a, const Image& b, int codes) {
  size_t n = 0;
  for (size_t i = 0; i + 3 < a.pixels.size() && i + 3 < b.pixels.size(); i += 4) {
    int d = 0;
    for (size_t k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a.pixels[i + k]) - int(b.pixels[i + k])));
    n += d > codes;
  }
  return n;
}

// load_gltf reorders a primitive's vertices for the kernel when the file's order is scattered;
// everything that names vertices maps back. On Blender's sleeve and character, loaded both ways (the
// file's order kept, and reordered with VertexOrder::always):
// - the reordering is not the identity (Primitive::file_vertex is filled) and moves every per-vertex
//   array with its vertex: file_order(k) holds the file's rest position k;
// - the weights at a bent time agree vertex for vertex through file_order (the same sums, so within
//   a float rounding: measured 0 here).
// A shuffled export (a tube written with its vertices and faces in random order) is reordered by
// default and `wrinkles weights` writes row k as file vertex k's: its rows are the ordered tube's
// through the shuffle; the ordered tube is left in the file's order.
TEST(Character, ReorderedVerticesMapBackToTheFilesOrder) {
  TempFolder dir;
  for (const std::string& file :
       {std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb", kCharacter}) {
    Scene kept, reordered;
    ASSERT_EQ(load_gltf(file, kept, {.vertex_order = VertexOrder::file}).message, "");
    ASSERT_EQ(load_gltf(file, reordered, {.vertex_order = VertexOrder::always}).message, "");
    const std::map<int, std::vector<float>> csv = weights_csv(run("weights " + file + " --time 1", dir).out);
    bool moved = false;
    for (int node : deformed_instances(reordered)) {
      std::vector<std::string> warnings;
      const InstanceMesh a = make_instance_mesh(kept, node, BiasSource::attribute, warnings);
      const InstanceMesh b = make_instance_mesh(reordered, node, BiasSource::attribute, warnings);
      ASSERT_EQ(a.vertex_count(), b.vertex_count());
      for (const Primitive& p : reordered.meshes[size_t(reordered.nodes[size_t(node)].mesh)].primitives)
        moved |= !p.file_vertex.empty();
      const std::vector<uint32_t> order = file_order(reordered, b);
      auto weights = [&](const Scene& scene, const InstanceMesh& m) {
        Pose pose;
        evaluate_pose(scene, 0, 1.0f, pose);
        std::vector<std::vector<float>> parts;
        deform_instance(scene, node, pose, parts);
        std::vector<float> deformed, w(m.vertex_count());
        concatenate(parts, deformed);
        Topology t;
        EXPECT_TRUE(build_topology(t, m.indices, m.rest.data(), m.vertex_count(), 0));
        WeightScratch scratch(t, 1);
        compute_weights(w, {}, t, deformed.data(), 0, {}, scratch);
        return w;
      };
      const std::vector<float> wa = weights(kept, a), wb = weights(reordered, b);
      const std::vector<float>& rows = csv.at(node);
      ASSERT_EQ(rows.size(), a.vertex_count());
      float apart = 0;
      for (size_t k = 0; k < a.vertex_count(); ++k) {
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(b.rest[3 * order[k] + c], a.rest[3 * k + c]) << "file vertex " << k;
        apart = std::max(apart, std::abs(wb[order[k]] - wa[k]));
        EXPECT_NEAR(rows[k], wa[k], 1e-6f) << "row " << k;
      }
      EXPECT_LE(apart, 1e-6f) << file << " node " << node;
      if (std::getenv("WRINKLES_TEST_VERBOSE"))
        std::printf("%s node %d: largest difference %g\n", file.c_str(), node, double(apart));
    }
    EXPECT_TRUE(moved) << file << ": the reordering left every primitive as it was";
  }
  // The tube in make_tube's order and shuffled, bent by a skin: its joints and rotations as
  // tools/demo_scenes.cpp exports the sleeve.
  TubeMesh tube = make_tube({.rings = 150, .segments = 100});  // 15,150 vertices: over the fetch cache
  auto export_tube = [&](const TubeMesh& t, const std::string& name) {
    ExportScene e;
    e.positions = t.positions;
    e.indices = t.indices;
    ExportJoint upper{
        .name = "upper_arm", .parent = -1, .translation = {0, 0, 0}, .inverse_bind = identity4()};
    ExportJoint fore{
        .name = "forearm", .parent = 0, .translation = {0, 0.5f, 0}, .inverse_bind = identity4()};
    fore.inverse_bind[13] = -0.5f;  // bind pose: translated up the tube
    e.skeleton = {upper, fore};
    for (size_t v = 0; v < t.vertex_count(); ++v) {
      e.joints.insert(e.joints.end(), {0, 1, 0, 0});
      e.weights.insert(e.weights.end(), {1 - t.forearm_weight[v], t.forearm_weight[v], 0, 0});
    }
    ExportRotation bend;  // the forearm 60 degrees towards -Z at 1 s
    bend.joint = 1;
    bend.times = {0, 1};
    bend.rotations = {0, 0, 0, 1, -0.5f, 0, 0, 0.8660254f};
    e.rotations = {bend};
    const std::string path = dir / name.c_str();
    EXPECT_EQ(write_glb(path, e).message, "");
    return path;
  };
  const std::string ordered = export_tube(tube, "ordered.glb");
  TubeMesh shuffled = tube;
  shuffle_tube(shuffled, 3);
  const std::string scattered = export_tube(shuffled, "shuffled.glb");
  for (const auto& [path, reordered] : {std::pair{ordered, false}, std::pair{scattered, true}}) {
    Scene scene;
    ASSERT_EQ(load_gltf(path, scene).message, "");
    bool moved = false;
    for (const Mesh& m : scene.meshes)
      for (const Primitive& p : m.primitives) moved |= !p.file_vertex.empty();
    EXPECT_EQ(moved, reordered) << path;
    const CliRun inspect = run("inspect " + path, dir);  // and inspect says which
    EXPECT_EQ(
        inspect.out.find("scattered in the file, are read in a kernel-friendly order") != std::string::npos,
        reordered)
        << inspect.out;
  }
  const auto a = weights_csv(run("weights " + ordered + " --time 1", dir).out);
  const auto b = weights_csv(run("weights " + scattered + " --time 1", dir).out);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  const std::vector<float>&wa = a.begin()->second, &wb = b.begin()->second;
  ASSERT_EQ(wa.size(), tube.vertex_count());
  ASSERT_EQ(wb.size(), tube.vertex_count());
  // shuffle_tube's vertex permutation, found by position (every position of the tube is distinct).
  std::map<std::array<float, 3>, size_t> where;
  for (size_t v = 0; v < tube.vertex_count(); ++v)
    where[{tube.positions[3 * v], tube.positions[3 * v + 1], tube.positions[3 * v + 2]}] = v;
  float top = 0;
  for (size_t k = 0; k < shuffled.vertex_count(); ++k) {
    const size_t v =
        where.at({shuffled.positions[3 * k], shuffled.positions[3 * k + 1], shuffled.positions[3 * k + 2]});
    EXPECT_NEAR(wb[k], wa[v], 1e-6f) << "row " << k;
    top = std::max(top, std::abs(wa[v]));
  }
  EXPECT_GT(top, 0.05f) << "the bend wrinkles the tube";
}

TEST(Character, GltfpackQuantizedCopyRendersLikeTheOriginal) {
  // gltfpack's defaults quantize the UVs to integers and put the way back in KHR_texture_transform on
  // the base colour and normal textures (scale 16.0037 here). Read through it, the copy's colour view
  // and shaded image match the original's but for the quantized positions' few edge pixels (measured:
  // 71 and 134 of 19,200 pixels more than 8 codes apart; with the transform stripped from the copy's
  // JSON, 766 and 1,042).
  TempFolder dir;
  for (const char* view : {"color", "shaded"}) {
    Image original, quantized;
    for (auto [file, image] :
         {std::pair{kCharacter, &original}, std::pair{kCompressed + "character_quantized.glb", &quantized}}) {
      const std::string out = dir / (std::string(view) + ".png").c_str();
      const CliRun r = run(
          "render " + file + " --time 0.5 --size 160x120 --samples 1 --view " + view + " --out " + out, dir);
      ASSERT_EQ(r.code, 0) << r.err;
      ASSERT_EQ(read_png(out, *image).message, "");
    }
    const size_t apart = pixels_apart(original, quantized, 8), total = original.pixels.size() / 4;
    if (std::getenv("WRINKLES_TEST_VERBOSE"))
      std::printf("%s: %zu of %zu pixels more than 8 codes apart\n", view, apart, total);
    EXPECT_LT(apart, total / 50) << view;
  }
}

// A character without a rig shows its dynamic wrinkles at once: built-in generic maps, said in
// render's line. Bent, its image differs from the flat-mapped one where the weights are (measured at
// 480x360, one sample: 580 pixels more than 4 codes apart, at the elbow); at rest, where every weight is 0 and no map is
// fetched, the two are the same image. A rig's maps are the artist's: add_generic_maps leaves them.
TEST(Character, AFileWithoutARigShowsItsDynamicWrinklesThroughGenericMaps) {
  TempFolder dir;
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  for (const char* time : {"1", "0"}) {
    Image generic, flat;
    for (auto [option, image] : {std::pair{"", &generic}, std::pair{" --no-generic-maps", &flat}}) {
      const std::string out =
          dir / (std::string("sleeve-") + (image == &flat ? "flat-" : "generic-") + time + ".png").c_str();
      const CliRun r = run("render " + sleeve + " --time " + time + " --yaw 250 --size 480x360 --samples 1" +
                               option + " --out " + out,
                           dir);
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_EQ(r.out.find("generic wrinkle maps: give a rig for your own") != std::string::npos,
                std::string(option).empty())
          << r.out;
      ASSERT_EQ(read_png(out, *image).message, "");
    }
    const size_t apart = pixels_apart(generic, flat, 4);
    if (std::string(time) == "1") {
      EXPECT_GT(apart, 300u) << "the bent sleeve's generic wrinkles";
    } else {
      EXPECT_EQ(apart, 0u) << "at rest";
    }
  }
  io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(io::load_character(sleeve, c, warnings).message, "");
  const float before = c.parts[0].map_uv[0][0];
  io::add_generic_maps(c);
  ASSERT_TRUE(c.generic_maps);
  EXPECT_EQ(c.maps.size(), 2u);
  EXPECT_EQ(c.stretch_map, 0);
  EXPECT_EQ(c.compress_map, 1);
  // Blender's sleeve: UV area 1, rest area 1.2486, rest diagonal 2.0199, so a tile of 2.0199 / 8 spans
  // 0.2525 * sqrt(1 / 1.2486) = 0.2259 UV units: 4.43 tiles per unit.
  EXPECT_NEAR(c.parts[0].map_uv[0][0] / before, 4.43f, 0.01f);
}

TEST(Character, VertexColoursMultiplyTheBaseColour) {
  // A quad with COLOR_0 (normalised u8: linear 0.8, 0.2, 0.1) and a white base colour factor: the colour
  // view shows the vertex colour, sRGB-encoded (0.8 -> 231, 0.2 -> 124, 0.1 -> 89).
  TempFolder dir;
  const std::string path = dir / "coloured.gltf";
  {
    // Two triangles covering x, y in [-1, 1] at z = 0, facing +z; colours repeated per vertex.
    const float positions[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const uint8_t colours[16] = {204, 51, 26, 255, 204, 51, 26, 255, 204, 51, 26, 255, 204, 51, 26, 255};
    const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
    std::string bin(reinterpret_cast<const char*>(positions), 48);
    bin.append(reinterpret_cast<const char*>(colours), 16).append(reinterpret_cast<const char*>(indices), 12);
    std::ofstream(dir / "coloured.bin", std::ios::binary) << bin;
    std::ofstream(path)
        << R"({"asset":{"version":"2.0"},"buffers":[{"uri":"coloured.bin","byteLength":76}],)"
           R"("bufferViews":[{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":16},{"buffer":0,"byteOffset":64,"byteLength":12}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},)"
           R"({"bufferView":1,"componentType":5121,"normalized":true,"count":4,"type":"VEC4"},)"
           R"({"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],)"
           R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1]}}],)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"COLOR_0":1},"indices":2,"material":0}]}],)"
           R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  }
  const std::string out = dir / "c.png";
  const CliRun r = run("render " + path + " --size 64x48 --samples 1 --view color --out " + out, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  Image img;
  ASSERT_EQ(read_png(out, img).message, "");
  const uint8_t* centre = &img.pixels[4 * (size_t(img.height / 2) * img.width + img.width / 2)];
  const int expected[3] = {231, 124, 89};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(int(centre[k]), expected[k], 2) << "channel " << k;
}

// A material's occlusion texture (glTF: ambient * (1 + strength * (red - 1))), as the occlusion view
// shows it (the stored value). A quad whose UVs run u = 0 .. 1 from x = -1 to 1 carries a 4x4
// occlusion texture whose left two columns are red 51 (0.2) and right two 255.
// - Strength 0.5: 1 + 0.5 * (0.2 - 1) = 0.6 (code 153) at a point in the dark half, 1 (255) in the
//   white half.
// - KHR_texture_transform scale (-1, 1), offset (1, 0) mirrors u, so the dark half lands on the
//   other side; with texCoord 1 (a set the base colour does not read) it is left out, with a warning.
TEST(Character, TheMaterialsOcclusionTextureDarkensTheAmbientTerm) {
  TempFolder dir;
  {
    Image texture;
    texture.width = texture.height = 4;
    texture.channels = 1;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) texture.pixels.push_back(x < 2 ? 51 : 255);
    ASSERT_EQ(write_png(dir / "occlusion.png", texture.view()).message, "");
    const float positions[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const float uvs[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
    std::string bin(reinterpret_cast<const char*>(positions), 48);
    bin.append(reinterpret_cast<const char*>(uvs), 32).append(reinterpret_cast<const char*>(indices), 12);
    std::ofstream(dir / "quad.bin", std::ios::binary) << bin;
  }
  auto file = [&](const std::string& name, const std::string& occlusion) {
    const std::string path = dir / name.c_str();
    std::ofstream(path)
        << R"({"asset":{"version":"2.0"},"buffers":[{"uri":"quad.bin","byteLength":92}],)"
           R"("bufferViews":[{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},{"buffer":0,"byteOffset":80,"byteLength":12}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},)"
           R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},)"
           R"({"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],)"
           R"("images":[{"uri":"occlusion.png"}],"textures":[{"source":0}],)"
           R"("materials":[{"occlusionTexture":)"
        << occlusion
        << R"(}],)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1,"TEXCOORD_1":1},"indices":2,"material":0}]}],)"
           R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
    return path;
  };
  // The occlusion view's red code at 3/8 and 5/8 of the image's width on its middle row: u = 0.25 and
  // 0.75 on the quad (it spans the middle half of the width), inside each half's texels.
  auto left_right = [&](const std::string& path, std::string* out_text = nullptr) {
    const std::string out = dir / "o.png";
    const CliRun r = run(
        "render " + path + " --size 64x48 --samples 1 --yaw 0 --pitch 0 --view occlusion --out " + out, dir);
    EXPECT_EQ(r.code, 0) << r.err;
    if (out_text) *out_text = r.err + r.out;
    Image img;
    EXPECT_EQ(read_png(out, img).message, "");
    if (img.pixels.empty()) return std::pair{-1, -1};
    const size_t row = size_t(img.height / 2) * img.width;
    return std::pair{int(img.pixels[4 * (row + 3 * img.width / 8)]),
                     int(img.pixels[4 * (row + 5 * img.width / 8)])};
  };
  const auto plain = left_right(file("plain.gltf", R"({"index":0,"strength":0.5})"));
  EXPECT_NEAR(plain.first, 153, 2);
  EXPECT_EQ(plain.second, 255);
  const auto mirrored = left_right(file(
      "mirrored.gltf",
      R"({"index":0,"strength":0.5,"extensions":{"KHR_texture_transform":{"scale":[-1,1],"offset":[1,0]}}})"));
  EXPECT_EQ(mirrored.first, 255);
  EXPECT_NEAR(mirrored.second, 153, 2);
  std::string said;
  const auto other_set = left_right(file("other_set.gltf", R"({"index":0,"texCoord":1})"), &said);
  EXPECT_EQ(other_set.first, 255);
  EXPECT_EQ(other_set.second, 255);
  EXPECT_NE(
      said.find("occlusionTexture reads TEXCOORD_1, which neither its base colour nor its normal texture "
                "reads; shading without it"),
      std::string::npos)
      << said;
}

TEST(Character, WeightsViewHasALegendInTheDisplayColourMap) {
  // The bar runs from ColorBrewer RdBu's darkest blue (#053061, s = -1) through #f7f7f7 (0) to its
  // darkest red (#67001f, +1), 12 pixels from the left edge and 34 from the bottom of the image, and
  // is wide enough for its three labels: under it, "-1 stretch", "0" and "compress +1" are three runs
  // of text columns with gaps of at least 6 pixels between them (at 320 wide they once ran into one
  // another, "-1 stretc0mpress +1"); --no-legend leaves the background there.
  TempFolder dir;
  const std::string out = dir / "w.png";
  auto pixel = [&](const Image& img, uint32_t x, uint32_t y) {
    const uint8_t* p = &img.pixels[(size_t(y) * img.width + x) * 4];
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  // Within 4 codes: the end pixels' centres sit at s = +-(1 - 1/bar width), 1 % inside the ends.
  auto near = [](std::array<int, 3> a, std::array<int, 3> b) {
    return std::abs(a[0] - b[0]) <= 4 && std::abs(a[1] - b[1]) <= 4 && std::abs(a[2] - b[2]) <= 4;
  };
  ASSERT_EQ(run("render " + kCharacter + " --time 1.04 --view weights --size 320x200 --out " + out, dir).code,
            0);
  Image img;
  ASSERT_EQ(read_png(out, img).message, "");
  const uint32_t y = 200 - 34 + 5;
  uint32_t bar_w = 0;  // the bar's pixels run from x = 12 until its light grey frame
  while (12 + bar_w < img.width && !near(pixel(img, 12 + bar_w, y), {200, 200, 200})) ++bar_w;
  EXPECT_GE(bar_w, 320u / 3);
  EXPECT_TRUE(near(pixel(img, 12, y), {0x05, 0x30, 0x61})) << pixel(img, 12, y)[0];
  EXPECT_TRUE(near(pixel(img, 12 + bar_w / 2, y), {0xf7, 0xf7, 0xf7}));
  EXPECT_TRUE(near(pixel(img, 12 + bar_w - 1, y), {0x67, 0x00, 0x1f}));
  ASSERT_EQ(
      run("render " + kCharacter + " --time 1.04 --view weights --no-legend --size 320x200 --out " + out, dir)
          .code,
      0);
  ASSERT_EQ(read_png(out, img).message, "");
  EXPECT_TRUE(near(pixel(img, 12 + bar_w / 2, y), pixel(img, 0, 0)));  // background
  ASSERT_EQ(run("render " + kCharacter + " --time 1.04 --view weights --size 320x240 --out " + out, dir).code,
            0);
  ASSERT_EQ(read_png(out, img).message, "");
  std::vector<bool> ink(img.width, false);  // columns with label text (light pixels) under the bar
  for (uint32_t row = 240 - 34 + 10 + 3; row < 240 - 34 + 10 + 18; ++row)
    for (uint32_t x = 0; x < img.width; ++x) ink[x] = ink[x] || pixel(img, x, row)[0] > 120;
  int runs = 0, gap = 100;
  for (uint32_t x = 0; x < img.width; ++x) {
    if (ink[x] && gap >= 6) ++runs;
    gap = ink[x] ? 0 : gap + 1;
  }
  EXPECT_EQ(runs, 3) << "three labels, apart";
}

}  // namespace
}  // namespace wr::io
