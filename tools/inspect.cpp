// `wrinkles inspect`: what a glTF file holds, as the dynamic-wrinkle core sees it.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "args.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/topology.h"

namespace wr::tools {
namespace {

const char* mode_name(int mode) {
  static const char* names[] = {"points",    "lines",          "line-loop",   "line-strip",
                                "triangles", "triangle-strip", "triangle-fan"};
  return mode >= 0 && mode <= 6 ? names[mode] : "unknown";
}

nlohmann::json describe(const io::Scene& s) {
  using nlohmann::json;
  json j;
  j["file"] = s.path;
  j["meshes"] = json::array();
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    const io::Mesh& mesh = s.meshes[m];
    json jm{{"index", m},
            {"name", mesh.name},
            {"primitives", json::array()},
            {"morph_targets", mesh.default_weights.size()},
            {"target_names", mesh.target_names}};
    std::vector<float> all;
    std::vector<uint32_t> all_indices;
    size_t vertices = 0, triangles = 0;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const io::Primitive& prim = mesh.primitives[p];
      json attributes = json::array();
      attributes.push_back("POSITION");
      if (!prim.normals.empty()) attributes.push_back("NORMAL");
      if (!prim.tangents.empty()) attributes.push_back("TANGENT");
      if (!prim.uv0.empty()) attributes.push_back("TEXCOORD_0");
      if (!prim.uv1.empty()) attributes.push_back("TEXCOORD_1");
      if (!prim.color0.empty()) attributes.push_back("COLOR_0");
      if (prim.influences >= 4) {
        attributes.push_back("JOINTS_0");
        attributes.push_back("WEIGHTS_0");
      }
      if (prim.influences >= 8) {
        attributes.push_back("JOINTS_1");
        attributes.push_back("WEIGHTS_1");
      }
      if (!prim.wrinkle_bias.empty()) attributes.push_back("_WRINKLE_BIAS");
      jm["primitives"].push_back({{"index", p},
                                  {"mode", mode_name(prim.mode)},
                                  {"vertices", prim.vertex_count},
                                  {"triangles", prim.indices.size() / 3},
                                  {"material", prim.material},
                                  {"morph_targets", prim.morph_positions.size()},
                                  {"attributes", attributes},
                                  {"vertices_reordered", !prim.file_vertex.empty()}});
      all.insert(all.end(), prim.positions.begin(), prim.positions.end());
      for (uint32_t i : prim.indices) all_indices.push_back(uint32_t(vertices) + i);
      vertices += prim.vertex_count;
      triangles += prim.indices.size() / 3;
    }
    // The topology the weights use (all primitives welded together): points, seams, and the faces
    // that never contribute (degenerate, or ill-conditioned slivers: docs/definition.md).
    Topology topology;
    expect_valid(
        build_topology(topology, all_indices, all.data(), vertices, 0));  // indices were checked at load
    jm["vertices"] = vertices;
    jm["triangles"] = triangles;
    jm["points"] = topology.point_count();
    jm["seam_vertices"] = topology.seam_vertex_count();
    jm["degenerate_triangles"] = topology.degenerate_face_count();
    jm["sliver_triangles"] = topology.ill_conditioned_face_count();
    j["meshes"].push_back(jm);
  }
  j["instances"] = json::array();
  const std::vector<int> deformed = io::deformed_instances(s);
  for (size_t n = 0; n < s.nodes.size(); ++n)
    if (s.nodes[n].mesh >= 0) {
      const bool is_deformed = std::find(deformed.begin(), deformed.end(), int(n)) != deformed.end();
      j["instances"].push_back({{"node", n},
                                {"name", s.nodes[n].name},
                                {"mesh", s.nodes[n].mesh},
                                {"skin", s.nodes[n].skin},
                                {"deformed", is_deformed}});
    }
  j["deformed_instances"] = deformed;
  j["nodes"] = s.nodes.size();
  j["skins"] = json::array();
  for (size_t k = 0; k < s.skins.size(); ++k)
    j["skins"].push_back({{"index", k}, {"name", s.skins[k].name}, {"joints", s.skins[k].joints.size()}});
  j["animations"] = json::array();
  for (size_t a = 0; a < s.animations.size(); ++a)
    j["animations"].push_back({{"index", a},
                               {"name", s.animations[a].name},
                               {"duration", s.animations[a].duration},
                               {"channels", s.animations[a].channels.size()}});
  j["textures"] = s.texture_images.size();
  j["images"] = json::array();
  for (const io::ImageRef& img : s.images)
    j["images"].push_back({{"name", img.name},
                           {"uri", img.uri},
                           {"mime_type", img.mime_type},
                           {"embedded", img.embedded},
                           {"bytes", img.bytes.size()}});
  j["materials"] = json::array();
  for (const io::Material& m : s.materials)
    j["materials"].push_back(
        {{"name", m.name}, {"normal_texture", m.normal_texture}, {"normal_image", m.normal_image}});
  j["extensions_used"] = s.extensions_used;
  j["extensions_required"] = s.extensions_required;
  j["warnings"] = s.warnings;
  return j;
}

// "KHR_mesh_quantization (required), KHR_texture_transform", or "".
std::string extension_list(const nlohmann::json& j) {
  std::string out;
  for (const auto& e : j["extensions_used"]) {
    const std::string name = e.get<std::string>();
    bool required = false;
    for (const auto& r : j["extensions_required"]) required |= r.get<std::string>() == name;
    out += (out.empty() ? "" : ", ") + name + (required ? " (required)" : "");
  }
  return out;
}

}  // namespace

constexpr const char* kUsage =
    "usage: wrinkles inspect FILE.gltf|FILE.glb [--json]\n"
    "Lists meshes and primitives (vertices, triangles, points after welding, seam vertices, degenerate and\n"
    "sliver triangles), nodes (deformed or static), skins, morph targets, animations, images, extensions\n"
    "and every warning. --json prints one JSON object.\n";
const CommandSpec& inspect_command() {
  static const CommandSpec spec{
      "inspect",  "what a glTF file holds: meshes, points after welding, skins, animations",
      kUsage,     {},
      {"--json"}, true};
  return spec;
}

int inspect(int argc, char** argv) {
  std::string file;
  bool as_json = false;
  CommandLine cl(inspect_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  file = cl.file();
  for (const auto& option : cl.options()) as_json |= option.first == "--json";
  if (file.empty()) {
    std::fprintf(stderr, "wrinkles inspect: no input file (try --help)\n");
    return 2;
  }
  io::Scene scene;
  if (Status error = io::load_gltf(file, scene); !error) {
    std::fprintf(stderr, "wrinkles inspect: %s\n", error.message.c_str());
    return 1;
  }
  const nlohmann::json j = describe(scene);
  if (as_json) {
    // A file name that is not UTF-8 is shown with U+FFFD for its stray bytes (JSON is UTF-8 text).
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return 0;
  }
  std::printf("%s\n", file.c_str());
  for (const auto& m : j["meshes"]) {
    std::printf(
        "  mesh %d \"%s\": %zu vertices, %zu triangles, %zu points after welding, %zu seam vertices, %zu morph targets\n",
        m["index"].get<int>(), m["name"].get<std::string>().c_str(), m["vertices"].get<size_t>(),
        m["triangles"].get<size_t>(), m["points"].get<size_t>(), m["seam_vertices"].get<size_t>(),
        m["morph_targets"].get<size_t>());
    if (m["degenerate_triangles"].get<size_t>() || m["sliver_triangles"].get<size_t>())
      std::printf(
          "    %zu degenerate and %zu sliver triangles (ill-conditioned at rest) give no wrinkle weight\n",
          m["degenerate_triangles"].get<size_t>(), m["sliver_triangles"].get<size_t>());
    for (const auto& p : m["primitives"])
      std::printf("    primitive %d: %s, %zu vertices, %zu triangles, material %d, attributes %s%s\n",
                  p["index"].get<int>(), p["mode"].get<std::string>().c_str(), p["vertices"].get<size_t>(),
                  p["triangles"].get<size_t>(), p["material"].get<int>(), p["attributes"].dump().c_str(),
                  p["vertices_reordered"].get<bool>()
                      ? " (its vertices, scattered in the file, are read in a kernel-friendly order; outputs "
                        "keep the file's)"
                      : "");
  }
  for (const auto& n : j["instances"])
    std::printf("  node %d \"%s\": mesh %d, skin %d, %s\n", n["node"].get<int>(),
                n["name"].get<std::string>().c_str(), n["mesh"].get<int>(), n["skin"].get<int>(),
                n["deformed"].get<bool>() ? "deformed (dynamic wrinkles)" : "static (drawn, not wrinkled)");
  for (const auto& s : j["skins"])
    std::printf("  skin %d \"%s\": %zu joints\n", s["index"].get<int>(), s["name"].get<std::string>().c_str(),
                s["joints"].get<size_t>());
  if (j["animations"].empty()) std::printf("  animations: none\n");
  for (const auto& a : j["animations"])
    std::printf("  animation %d \"%s\": %.4g s, %zu channels\n", a["index"].get<int>(),
                a["name"].get<std::string>().c_str(), a["duration"].get<double>(),
                a["channels"].get<size_t>());
  std::printf("  %zu textures, %zu images, %zu materials\n", j["textures"].get<size_t>(), j["images"].size(),
              j["materials"].size());
  for (const auto& img : j["images"])
    std::printf("    image \"%s\": %s, %zu bytes%s\n", img["name"].get<std::string>().c_str(),
                img["mime_type"].get<std::string>().empty() ? "type not given"
                                                            : img["mime_type"].get<std::string>().c_str(),
                img["bytes"].get<size_t>(), img["embedded"].get<bool>() ? ", embedded" : "");
  if (!extension_list(j).empty()) std::printf("  extensions: %s\n", extension_list(j).c_str());
  bool seams = false;
  for (const auto& m : j["meshes"]) seams |= m["seam_vertices"].get<size_t>() > 0;
  if (seams)
    std::printf(
        "  (seam vertices share their position with another vertex: exporters split vertices for UVs, normals\n"
        "   and materials; the wrinkle weights weld them back into one point)\n");
  for (const auto& w : j["warnings"]) std::printf("  warning: %s\n", w.get<std::string>().c_str());
  return 0;
}

}  // namespace wr::tools
