// `wrinkles rig init`: a starter rig for a character: its normal map, regions named after
// its morph targets and driven by them (ARKit's blendshapes map to the usual face regions), and flat
// placeholder wrinkle maps and empty masks for the artist to paint. The rig loads as it is.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "text.h"  // io's UTF-8 check (src/io)
#include "wrinkles/io/atomic_file.h"
#include "wrinkles/io/capture.h"
#include "character.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/png.h"
#include "wrinkles/io/rig.h"

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles rig init FILE.glb|FILE.gltf --out RIG.json [--node NAME|INDEX] [--size N]\n"
    "                         [--capture TAKE.csv [--capture-fps F]]\n"
    "Writes a starter wrinkle rig for a character: its mesh node (of the deformed nodes with morph\n"
    "targets the one with the most vertices, unless --node names a deformed one), its material's normal\n"
    "map (or a flat placeholder when it has none), one region per morph target driven by it, or, where\n"
    "the targets are ARKit's blendshapes, the usual face regions (forehead, brows, eyes, nose, mouth\n"
    "corners, chin) with ARKit presets; and beside the rig, named after it (RIG_stretch.png...), flat\n"
    "placeholder stretch and compress maps and empty region masks (N x N, N in [16, 8192], default\n"
    "512) for the artist to paint. Existing placeholder files are kept; an existing RIG.json is not\n"
    "overwritten. --capture starts from a facial-capture take (Live Link Face CSV, or `time` and ARKit\n"
    "columns; its timecodes at --capture-fps, default 30): the rig plays it, the face regions are\n"
    "driven by the take's ARKit columns, and the take moves the mesh's ARKit-named morph targets.\n"
    "`wrinkles view RIG.json` opens it as it is.\n";

int fail(const std::string& message, int code = 1) { return report("rig init", message, code); }

// A region of the preset: its ARKit blendshapes and coefficients (s > 0 compresses the region).
struct PresetRegion {
  const char* name;
  std::vector<std::pair<const char*, float>> sources;
};

// The usual face regions and the ARKit blendshapes that wrinkle them: raised brows fold the
// forehead, lowered ones fold the brows and between them, squints make crow's feet, smiles the
// nasolabial folds, a sneer the nose, a shrug or pucker the chin; opposite expressions stretch.
const std::vector<PresetRegion>& arkit_preset() {
  static const std::vector<PresetRegion> preset = {
      {"forehead",
       {{"browInnerUp", 1.0f},
        {"browOuterUpLeft", 0.5f},
        {"browOuterUpRight", 0.5f},
        {"browDownLeft", -0.5f},
        {"browDownRight", -0.5f}}},
      {"brow_left", {{"browDownLeft", 1.0f}, {"browOuterUpLeft", -1.0f}}},
      {"brow_right", {{"browDownRight", 1.0f}, {"browOuterUpRight", -1.0f}}},
      {"between_brows", {{"browDownLeft", 0.5f}, {"browDownRight", 0.5f}, {"browInnerUp", -0.5f}}},
      {"eye_left", {{"eyeSquintLeft", 1.0f}, {"cheekSquintLeft", 0.5f}, {"eyeWideLeft", -1.0f}}},
      {"eye_right", {{"eyeSquintRight", 1.0f}, {"cheekSquintRight", 0.5f}, {"eyeWideRight", -1.0f}}},
      {"nose", {{"noseSneerLeft", 0.5f}, {"noseSneerRight", 0.5f}}},
      {"mouth_left", {{"mouthSmileLeft", 1.0f}, {"mouthStretchLeft", -1.0f}}},
      {"mouth_right", {{"mouthSmileRight", 1.0f}, {"mouthStretchRight", -1.0f}}},
      {"lips", {{"mouthPucker", 1.0f}, {"mouthFunnel", 0.5f}}},
      {"chin", {{"mouthShrugLower", 1.0f}, {"mouthPucker", 0.5f}, {"jawOpen", -1.0f}}},
  };
  return preset;
}

size_t vertex_count(const io::Scene& scene, int node) {
  size_t n = 0;
  for (const io::Primitive& p : scene.meshes[size_t(scene.nodes[size_t(node)].mesh)].primitives)
    n += p.vertex_count;
  return n;
}

// The node to rig: --node (which must be deformed), else among the deformed nodes with morph
// targets the one with the most vertices (a head, not the eye that also carries the visemes), else
// the deformed node with the most vertices; -1 if there is none. `why` says how it was chosen.
int rig_node(const io::Scene& scene, const std::string& name, std::string& why) {
  const std::vector<int> deformed = io::deformed_instances(scene);
  if (!name.empty()) {
    const int n = io::find_mesh_node(scene, name);
    why = "as --node asked";
    if (n >= 0 && std::find(deformed.begin(), deformed.end(), n) == deformed.end()) return -2;  // static
    return n;
  }
  int best = -1;
  size_t with_morphs = 0;
  for (int n : deformed)
    if (!scene.meshes[size_t(scene.nodes[size_t(n)].mesh)].default_weights.empty()) {
      ++with_morphs;
      if (best < 0 || vertex_count(scene, n) > vertex_count(scene, best)) best = n;
    }
  if (best >= 0) {
    why = with_morphs == 1 ? "the node with morph targets"
                           : "the most vertices (" + std::to_string(vertex_count(scene, best)) + ") of the " +
                                 std::to_string(with_morphs) + " nodes with morph targets";
    return best;
  }
  for (int n : deformed)
    if (best < 0 || vertex_count(scene, n) > vertex_count(scene, best)) best = n;
  why = deformed.size() == 1 ? "the deformed node (no morph targets)"
                             : "the most vertices of the " + std::to_string(deformed.size()) +
                                   " deformed nodes (none has morph targets)";
  return best;
}

// Whether the node's mesh has a material normal texture (the rig's base map by default).
bool has_normal_texture(const io::Scene& scene, int node) {
  for (const io::Primitive& p : scene.meshes[size_t(scene.nodes[size_t(node)].mesh)].primitives)
    if (p.material >= 0 && scene.materials[size_t(p.material)].normal_image >= 0) return true;
  return false;
}

// The regions: the ARKit preset where at least 8 of the targets are ARKit blendshapes (each source
// names the target as the file spells it), else one region per target driven by it.
std::vector<io::Region> starter_regions(const io::Mesh& mesh, bool& arkit) {
  std::vector<std::string> targets = mesh.target_names;
  targets.resize(mesh.default_weights.size());
  for (size_t t = 0; t < targets.size(); ++t)
    if (targets[t].empty()) targets[t] = std::to_string(t);  // unnamed: by index
  std::vector<int> target_of(52, -1);
  for (size_t t = 0; t < targets.size(); ++t)
    if (const int k = io::arkit_index(targets[t]); k >= 0 && target_of[size_t(k)] < 0)
      target_of[size_t(k)] = int(t);
  arkit = std::count_if(target_of.begin(), target_of.end(), [](int t) { return t >= 0; }) >= 8;
  std::vector<io::Region> regions;
  auto add = [&](const std::string& name, io::WeightSource source) {
    io::Region r;
    r.name = name;
    r.mask = uint32_t(regions.size() / 4);
    r.channel = uint32_t(regions.size() % 4);
    r.weight = std::move(source);
    regions.push_back(std::move(r));
  };
  if (arkit) {
    for (const PresetRegion& p : arkit_preset()) {
      io::WeightSource s;
      s.kind = io::WeightSource::Kind::morph;
      for (const auto& [blendshape, c] : p.sources)
        if (const int t = target_of[size_t(io::arkit_index(blendshape))]; t >= 0) {
          s.morph_names.push_back(targets[size_t(t)]);
          s.morph_coefficients.push_back(c);
        }
      if (!s.morph_names.empty()) add(p.name, s);
    }
  } else {
    std::vector<std::string> used;
    for (const std::string& t : targets) {
      io::WeightSource s;
      s.kind = io::WeightSource::Kind::morph;
      s.morph_names = {t};
      s.morph_coefficients = {1.0f};
      std::string name = t;
      while (std::find(used.begin(), used.end(), name) != used.end()) name += "_";
      used.push_back(name);
      add(name, s);
    }
  }
  if (regions.empty()) add("region", io::WeightSource{});  // no morph targets: one constant region
  return regions;
}

// `w` x `w` pixels of `texel` (channels = its size), written unless the file is already there.
Status placeholder(const std::string& path, uint32_t w, std::vector<uint8_t> texel, bool& kept) {
  std::error_code ec;
  kept = std::filesystem::exists(path, ec);
  if (kept) return {};
  io::Image img;
  img.width = img.height = w;
  img.channels = uint32_t(texel.size());
  img.bits = 8;
  img.pixels.reserve(size_t(w) * w * texel.size());
  for (size_t i = 0; i < size_t(w) * w; ++i) img.pixels.insert(img.pixels.end(), texel.begin(), texel.end());
  return io::write_png(path, img.view());
}

struct RigInitOptions {
  std::string file, out, node, capture;
  uint32_t size = 512;
  float capture_fps = 30.0f;
  bool fps_given = false;
};

// The face regions driven by a take's ARKit columns (the preset's blendshapes that the take has).
std::vector<io::Region> capture_regions(const io::CaptureTake& take) {
  std::vector<io::Region> regions;
  for (const PresetRegion& p : arkit_preset()) {
    io::Region r;
    r.name = p.name;
    r.weight.kind = io::WeightSource::Kind::capture;
    for (const auto& [blendshape, c] : p.sources)
      if (take.column_of[size_t(io::arkit_index(blendshape))] >= 0)
        r.weight.morph_names.push_back(io::kArkitBlendshapes[size_t(io::arkit_index(blendshape))]),
            r.weight.morph_coefficients.push_back(c);
    if (r.weight.morph_names.empty()) continue;
    r.mask = uint32_t(regions.size() / 4);
    r.channel = uint32_t(regions.size() % 4);
    regions.push_back(std::move(r));
  }
  return regions;
}

int parse_rig_init(int argc, char** argv, RigInitOptions& o) {
  CommandLine cl(rig_init_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  o.file = cl.file();
  for (const auto& [a, value] : cl.options()) {
    if (a == "--out")
      o.out = value;
    else if (a == "--node")
      o.node = value;
    else if (a == "--capture")
      o.capture = value;
    else if (a == "--capture-fps") {
      if (!number_option("rig init", a, value.c_str(), o.capture_fps, io::kMinCaptureFps, io::kMaxCaptureFps))
        return 2;
      o.fps_given = true;
    } else if (a == "--size") {
      const char* p = value.c_str();
      uint64_t s = 0;
      if (!parse_digits(p, 8192, s) || *p != '\0' || s < 16)
        return fail("--size must be a whole number in [16, 8192], got '" + value + "'", 2);
      o.size = uint32_t(s);
    } else
      return fail("unknown option '" + a + "' (try --help)", 2);
  }
  if (o.file.empty()) return fail("no input file (try --help)", 2);
  if (o.out.empty()) return fail("--out is required (RIG.json)", 2);
  if (o.out.size() < 5 || o.out.compare(o.out.size() - 5, 5, ".json") != 0)
    return fail("--out " + o.out + ": a rig file's name ends in .json", 2);
  if (o.fps_given && o.capture.empty()) return fail("--capture-fps needs --capture TAKE.csv", 2);
  // The rig stores these names (and its placeholders' names, made from --out's) as JSON text.
  for (const auto& [what, name] : {std::pair{"--out", &o.out}, {"FILE", &o.file}, {"--capture", &o.capture}})
    if (!io::detail::valid_utf8(*name))
      return fail(std::string(what) + " " + io::detail::printable(*name) +
                      ": the name is not UTF-8 text, which a rig file (JSON) cannot hold",
                  2);
  return -1;
}

int rig_init(int argc, char** argv) {
  RigInitOptions o;
  if (const int r = parse_rig_init(argc, argv, o); r >= 0) return r;
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.out, ec))
    return fail(o.out + ": exists; rig init does not overwrite a rig (remove it or give another --out)");
  io::CaptureTake take;
  if (!o.capture.empty())
    if (Status e = io::load_capture(o.capture, o.capture_fps, take); !e) return fail(e.message);
  io::Scene scene;
  if (Status e = io::load_gltf(o.file, scene); !e) return fail(e.message);
  std::string why;
  const int node = rig_node(scene, o.node, why);
  if (node == -2)
    return fail(
        o.file + ": --node " + o.node +
            " is static (no skin, no morph targets): its mesh never changes shape, so it has no dynamic wrinkles "
            "and no morph targets to drive regions; rig a deformed node",
        1);
  if (node < 0)
    return fail(o.file + (o.node.empty() ? ": has no deformed mesh (no skin, no morph targets) to rig"
                                         : ": --node " + o.node + ": no mesh node named or numbered so"));
  const io::Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(node)].mesh)];

  const fs::path rig_dir = fs::absolute(fs::path(o.out)).parent_path();
  std::string stem = fs::path(o.out).filename().string();
  stem = stem.substr(0, stem.size() - 5);  // "s.json" -> "s", "s.rig.json" -> "s.rig": distinct placeholders
  io::Rig rig;
  rig.mesh_file = fs::relative(fs::absolute(o.file), rig_dir, ec).string();
  if (rig.mesh_file.empty()) rig.mesh_file = fs::absolute(o.file).string();
  rig.nodes = {scene.nodes[size_t(node)].name.empty() ? std::to_string(node)
                                                      : scene.nodes[size_t(node)].name};
  // The base normal map: the material's own, by default (an external file, or embedded in the glb).
  bool arkit = false;
  rig.regions = starter_regions(mesh, arkit);
  if (!o.capture.empty()) {  // the take drives the face regions (and, on load, the ARKit-named morph targets)
    rig.regions = capture_regions(take);
    if (rig.regions.empty())
      return fail(o.capture + ": none of the face regions' ARKit blendshapes is a column of the take");
    rig.capture.file = fs::relative(fs::absolute(o.capture), rig_dir, ec).string();
    if (rig.capture.file.empty()) rig.capture.file = fs::absolute(o.capture).string();
    rig.capture.fps = o.capture_fps;
  }
  for (const char* role : {"stretch", "compress"}) {
    io::WrinkleMap m;
    m.name = role;
    m.file = stem + "_" + role + ".png";
    rig.maps.push_back(m);
  }
  const size_t mask_count = rig.regions.size() > 1 ? (rig.regions.size() + 3) / 4 : 0;
  for (size_t m = 0; m < mask_count; ++m)
    rig.masks.push_back(stem + "_regions_" + std::to_string(m) + ".png");
  // Without a material normal texture the rig brings a flat base map, so every command bakes it.
  const bool own_base = !has_normal_texture(scene, node);
  if (own_base) rig.base_normal_map = stem + "_base.png";

  // The placeholders this run creates; a failure before the rig is in place removes them again, so
  // a failed init leaves the folder as it was (files that were already there are never touched).
  std::vector<std::string> kept, created;
  auto undo = [&](const std::string& message) {
    for (const std::string& f : created) fs::remove(rig_dir / f, ec);
    return fail(message + (created.empty() ? "" : " (the placeholders it wrote were removed)"));
  };
  auto write = [&](const std::string& name, std::vector<uint8_t> texel) {
    bool was_there = false;
    const Status e = placeholder((rig_dir / name).string(), o.size, std::move(texel), was_there);
    if (e) (was_there ? kept : created).push_back(name);
    return e;
  };
  for (const io::WrinkleMap& m : rig.maps)
    if (Status e = write(m.file, {128, 128, 255}); !e) return undo(e.message);
  for (const std::string& m : rig.masks)
    if (Status e = write(m, {0, 0, 0, 0}); !e) return undo(e.message);
  if (own_base)
    if (Status e = write(rig.base_normal_map, {128, 128, 255}); !e) return undo(e.message);
  const std::string text = io::rig_text(rig);
  if (text.empty())
    return undo(o.out + ": a name in the rig is not UTF-8 text, which a rig file (JSON) cannot hold");
  io::AtomicFile out(o.out);
  if (!out.ok()) return undo(out.error().message);
  if (std::fwrite(text.data(), 1, text.size(), out.file()) != text.size())
    return undo(o.out + ": write failed (" + std::strerror(errno) + ")");
  if (Status e = out.commit(); !e) return undo(e.message);
  io::Rig check;  // what was written loads as it is
  expect_valid(io::load_rig(o.out, check));

  auto count = [](size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::printf("wrinkles rig init: wrote %s: node \"%s\" (%s), %s (%s), %s\n", o.out.c_str(),
              rig.nodes[0].c_str(), why.c_str(), count(rig.regions.size(), "region", "regions").c_str(),
              !o.capture.empty()             ? "ARKit face preset driven by the take"
              : arkit                        ? "ARKit face preset"
              : mesh.default_weights.empty() ? "no morph targets: one constant region"
                                             : "one per morph target",
              count(rig.masks.size(), "mask", "masks").c_str());
  if (rig.masks.empty())
    std::printf(
        "  paint %s_stretch.png and %s_compress.png (placeholders now: flat); one region covers the whole mesh, so no masks\n",
        stem.c_str(), stem.c_str());
  else
    std::printf(
        "  paint %s_stretch.png, %s_compress.png and the masks %s_regions_*.png (placeholders now: flat, empty)\n",
        stem.c_str(), stem.c_str(), stem.c_str());
  if (own_base)
    std::printf("  the mesh has no normal texture: %s is a flat base map\n", rig.base_normal_map.c_str());
  for (const std::string& k : kept) std::printf("  kept the existing %s\n", k.c_str());
  if (!o.capture.empty()) {
    size_t moved = 0;
    for (const std::string& t : mesh.target_names)
      moved += io::arkit_index(t) >= 0 && take.column_of[size_t(io::arkit_index(t))] >= 0;
    std::printf(
        "  the take %s (%.2f s) plays in the rig; it also moves %zu of the mesh's morph targets (those named as its ARKit columns)\n",
        rig.capture.file.c_str(), double(take.duration()), moved);
  }
  std::printf("  then: %s view %s\n", g_program, o.out.c_str());
  return 0;
}

}  // namespace

const CommandSpec& rig_init_command() {
  static const CommandSpec spec{
      "rig init", "a starter wrinkle rig for a character (regions from its morph targets)",
      kUsage,     {"--out", "--node", "--size", "--capture", "--capture-fps"},
      {},         true};
  return spec;
}

int rig(int argc, char** argv) {
  if (argc >= 1 && !std::strcmp(argv[0], "init")) return rig_init(argc - 1, argv + 1);
  if (argc >= 1 && (!std::strcmp(argv[0], "--help") || !std::strcmp(argv[0], "-h"))) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  return report("rig",
                argc >= 1
                    ? std::string("unknown action '") + argv[0] + "' (the one action is init; try --help)"
                    : "give an action: init (try --help)",
                2);
}

}  // namespace wr::tools
