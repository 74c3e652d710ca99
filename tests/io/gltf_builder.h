// Writes small glTF files for the tests: JSON built with nlohmann, one binary buffer, as .gltf with
// an external .bin or as .glb. Each helper says what it adds; values are chosen so expected results
// can be worked out on paper.
#pragma once

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace wr::test {

struct GltfBuilder {
  nlohmann::json j = {{"asset", {{"version", "2.0"}}}};
  std::vector<uint8_t> bin;

  // Appends raw data (4-byte aligned) as a bufferView; returns its index.
  int view(const void* data, size_t bytes, size_t stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (stride) v["byteStride"] = stride;
    bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size() - 1);
  }
  int accessor(int buffer_view, int component_type, size_t count, const char* type, bool normalized = false,
               size_t offset = 0) {
    nlohmann::json a = {{"bufferView", buffer_view},
                        {"componentType", component_type},
                        {"count", count},
                        {"type", type},
                        {"byteOffset", offset}};
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size() - 1);
  }
  int floats(const std::vector<float>& v, const char* type, size_t components) {
    return accessor(view(v.data(), v.size() * 4), 5126, v.size() / components, type);
  }
  int vec3(const std::vector<float>& v) {
    const int a = floats(v, "VEC3", 3);
    std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
    for (size_t i = 0; i < v.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], v[i]);
      hi[i % 3] = std::max(hi[i % 3], v[i]);
    }
    j["accessors"][size_t(a)]["min"] = lo;
    j["accessors"][size_t(a)]["max"] = hi;
    return a;
  }
  int indices(const std::vector<uint16_t>& v) {
    return accessor(view(v.data(), v.size() * 2), 5123, v.size(), "SCALAR");
  }
  int node(nlohmann::json n) {
    j["nodes"].push_back(std::move(n));
    return int(j["nodes"].size() - 1);
  }
  void scene(std::vector<int> roots) { j["scenes"] = {{{"nodes", roots}}}, j["scene"] = 0; }

  void finish() { j["buffers"] = {{{"byteLength", bin.size()}}}; }

  std::string write_gltf(const std::string& folder, const std::string& name) {
    finish();
    const std::string bin_name = name + ".bin";
    j["buffers"][0]["uri"] = bin_name;
    std::ofstream(folder + "/" + bin_name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
    std::ofstream(folder + "/" + name + ".gltf") << j.dump(1);
    return folder + "/" + name + ".gltf";
  }

  std::string write_glb(const std::string& folder, const std::string& name) {
    finish();
    std::string json = j.dump();
    while (json.size() % 4) json += ' ';
    std::vector<uint8_t> payload = bin;
    while (payload.size() % 4) payload.push_back(0);
    const uint32_t total = 12 + 8 + uint32_t(json.size()) + 8 + uint32_t(payload.size());
    std::ofstream out(folder + "/" + name + ".glb", std::ios::binary);
    auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
    out.write("glTF", 4);
    u32(2);
    u32(total);
    u32(uint32_t(json.size()));
    out.write("JSON", 4);
    out.write(json.data(), std::streamsize(json.size()));
    u32(uint32_t(payload.size())), out.write("BIN\0", 4),
        out.write(reinterpret_cast<const char*>(payload.data()), std::streamsize(payload.size()));
    return folder + "/" + name + ".glb";
  }
};

// Adds a sampler (input and output accessors) and a channel driving `path` of `node`.
inline void add_channel(nlohmann::json& anim, int input, int output, int node, const char* path,
                        const char* interpolation = "LINEAR") {
  nlohmann::json sampler, channel, target;
  sampler["input"] = input;
  sampler["output"] = output;
  sampler["interpolation"] = interpolation;
  anim["samplers"].push_back(sampler);
  target["node"] = node;
  target["path"] = path;
  channel["sampler"] = anim["samplers"].size() - 1;
  channel["target"] = target;
  anim["channels"].push_back(channel);
}

inline nlohmann::json animation(const char* name, int input, int output, int node, const char* path) {
  nlohmann::json anim;
  anim["name"] = name;
  anim["samplers"] = nlohmann::json::array();
  anim["channels"] = nlohmann::json::array();
  add_channel(anim, input, output, node, path);
  return anim;
}

// A skinned strip two quads tall: vertices (x, y) for x in {0, 1}, y in {0, 1, 2}; rows 0 and 1
// follow joint 0 (at the origin), row 2 follows joint 1 (at y = 1, a child of joint 0). The
// animation "lift" moves joint 1 from y = 1 (t = 0) to y = 2 (t = 1), so at time t the top quad is
// 1 + t tall: its faces stretch to s = (1 - (1 + t)) / 1 = -t, the bottom quad keeps s = 0.
// With `armature`, the joints hang under an extra node whose animation "move" translates, rotates
// and uniformly scales the whole character (by 3 at t = 1).
inline GltfBuilder skinned_strip(bool armature = false) {
  GltfBuilder b;
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0};
  const std::vector<uint16_t> idx = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
  const std::vector<uint8_t> joints = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                       0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  const int p = b.vec3(pos), i = b.indices(idx);
  const int jo = b.accessor(b.view(joints.data(), joints.size()), 5121, 6, "VEC4");
  const int w = b.floats(weights, "VEC4", 4);
  nlohmann::json prim;
  prim["attributes"] = {{"POSITION", p}, {"JOINTS_0", jo}, {"WEIGHTS_0", w}};
  prim["indices"] = i;
  nlohmann::json mesh;
  mesh["name"] = "strip";
  mesh["primitives"] = nlohmann::json::array({prim});
  b.j["meshes"] = nlohmann::json::array({mesh});
  const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,   // joint 0 at the origin
                                  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};  // joint 1 at y = 1
  const int ibm_a = b.floats(ibm, "MAT4", 16);
  const int mesh_node = b.node({{"name", "strip"}, {"mesh", 0}, {"skin", 0}});
  const int j0_child = mesh_node + 2;  // "tip", added right after "root"
  const int j0 = b.node({{"name", "root"}, {"children", {j0_child}}});
  const int j1 = b.node({{"name", "tip"}, {"translation", {0, 1, 0}}});
  nlohmann::json skin;
  skin["joints"] = {j0, j1};
  skin["inverseBindMatrices"] = ibm_a;
  skin["skeleton"] = j0;
  b.j["skins"] = nlohmann::json::array({skin});
  const std::vector<float> times = {0, 1}, lift = {0, 1, 0, 0, 2, 0};
  const int ti = b.floats(times, "SCALAR", 1), lo = b.floats(lift, "VEC3", 3);
  b.j["animations"].push_back(animation("lift", ti, lo, j1, "translation"));
  if (armature) {
    const int arm = b.node({{"name", "armature"}, {"children", {j0}}});
    // "lift" also moves the armature: translation, a rotation about (1, 1, 0) and scale 3 by t = 1.
    const std::vector<float> move = {0, 0, 0, 5, -2, 7}, scale = {1, 1, 1, 3, 3, 3};
    const float s = std::sin(0.6f), c = std::cos(0.6f);
    const std::vector<float> turn = {0, 0, 0, 1, s / std::sqrt(2.0f), s / std::sqrt(2.0f), 0, c};
    const int mo = b.floats(move, "VEC3", 3), sc = b.floats(scale, "VEC3", 3), tu = b.floats(turn, "VEC4", 4);
    auto& anim = b.j["animations"][0];
    add_channel(anim, ti, mo, arm, "translation");
    add_channel(anim, ti, sc, arm, "scale");
    add_channel(anim, ti, tu, arm, "rotation");
    b.scene({mesh_node, arm});
  } else {
    b.scene({mesh_node, j0});
  }
  return b;
}

// A quad (0,0) (2,0) (0,2) (2,2) as two triangles, face 0 = (0, 1, 2), face 1 = (2, 1, 3), with one
// morph target that moves vertex 2 down by 1. At morph weight w, vertex 2 is at (0, 2 - w): face 0's
// area is 2 - w (s = w / 2) and face 1 keeps area 2 (|(2, w - 2) x (2, w)| / 2 = 2, s = 0). The
// animation "squash" takes the weight from 0 (t = 0) to 1 (t = 1).
inline GltfBuilder morph_quad() {
  GltfBuilder b;
  const std::vector<float> pos = {0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 0};
  const std::vector<float> delta = {0, 0, 0, 0, 0, 0, 0, -1, 0, 0, 0, 0};
  const std::vector<uint16_t> idx = {0, 1, 2, 2, 1, 3};
  const int p = b.vec3(pos), d = b.vec3(delta), i = b.indices(idx);
  nlohmann::json prim;
  prim["attributes"] = {{"POSITION", p}};
  prim["indices"] = i;
  prim["targets"] = nlohmann::json::array({nlohmann::json{{"POSITION", d}}});
  nlohmann::json mesh;
  mesh["name"] = "quad";
  mesh["weights"] = {0.0};
  mesh["primitives"] = nlohmann::json::array({prim});
  b.j["meshes"] = nlohmann::json::array({mesh});
  b.node({{"name", "quad"}, {"mesh", 0}});
  const std::vector<float> times = {0, 1}, w = {0, 1};
  const int ti = b.floats(times, "SCALAR", 1), wo = b.floats(w, "SCALAR", 1);
  b.j["animations"].push_back(animation("squash", ti, wo, 0, "weights"));
  b.scene({0});
  return b;
}

}  // namespace wr::test
