#include "wrinkles/io/gltf_write.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <sstream>

#include "wrinkles/io/atomic_file.h"

namespace wr::io {
namespace {

// Appends `bytes` to the buffer as a new buffer view (4-byte aligned) and an accessor over it.
int add_accessor(tinygltf::Model& m, const void* data, size_t count, int component, int type,
                 size_t element_bytes, int target, std::vector<double> min = {},
                 std::vector<double> max = {}) {
  std::vector<unsigned char>& buffer = m.buffers[0].data;
  while (buffer.size() % 4) buffer.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  view.byteLength = count * element_bytes;
  if (target) view.target = target;
  const unsigned char* p = static_cast<const unsigned char*>(data);
  buffer.insert(buffer.end(), p, p + count * element_bytes);
  m.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = int(m.bufferViews.size() - 1);
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

}  // namespace

namespace {

// The one triangle primitive: positions (with their bounds, as glTF requires), normals, UVs, skin.
tinygltf::Primitive export_primitive(tinygltf::Model& m, const ExportScene& s) {
  const size_t V = s.positions.size() / 3;
  std::vector<double> lo(3, 1e300), hi(3, -1e300);
  for (size_t v = 0; v < V; ++v)
    for (size_t k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], double(s.positions[3 * v + k])),
      hi[k] = std::max(hi[k], double(s.positions[3 * v + k]));
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = add_accessor(m, s.positions.data(), V, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TYPE_VEC3, 12, TINYGLTF_TARGET_ARRAY_BUFFER, lo, hi);
  if (!s.normals.empty())
    prim.attributes["NORMAL"] = add_accessor(m, s.normals.data(), V, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                             TINYGLTF_TYPE_VEC3, 12, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!s.uvs.empty())
    prim.attributes["TEXCOORD_0"] = add_accessor(m, s.uvs.data(), V, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                 TINYGLTF_TYPE_VEC2, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
  const bool skinned = !s.joints.empty() && !s.skeleton.empty();
  if (skinned) {
    prim.attributes["JOINTS_0"] = add_accessor(m, s.joints.data(), V, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                               TINYGLTF_TYPE_VEC4, 8, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["WEIGHTS_0"] = add_accessor(m, s.weights.data(), V, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                TINYGLTF_TYPE_VEC4, 16, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  prim.indices = add_accessor(m, s.indices.data(), s.indices.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                              TINYGLTF_TYPE_SCALAR, 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return prim;
}

// The joints (nodes 0 .. J-1), then the mesh node, its skin, and the default scene.
void export_nodes(tinygltf::Model& m, const ExportScene& s) {
  const bool skinned = !s.joints.empty() && !s.skeleton.empty();
  tinygltf::Scene scene;
  // Joints first (nodes 0..J-1), then the mesh node.
  for (const ExportJoint& j : s.skeleton) {
    tinygltf::Node n;
    n.name = j.name;
    n.translation = {j.translation[0], j.translation[1], j.translation[2]};
    m.nodes.push_back(n);
  }
  for (size_t j = 0; j < s.skeleton.size(); ++j) {
    if (s.skeleton[j].parent >= 0)
      m.nodes[size_t(s.skeleton[j].parent)].children.push_back(int(j));
    else
      scene.nodes.push_back(int(j));
  }
  tinygltf::Node mesh_node;
  mesh_node.name = s.mesh_name;
  mesh_node.mesh = 0;
  if (skinned) {
    tinygltf::Skin skin;
    skin.name = "skeleton";
    std::vector<float> ibm;
    for (size_t j = 0; j < s.skeleton.size(); ++j) {
      skin.joints.push_back(int(j));
      ibm.insert(ibm.end(), s.skeleton[j].inverse_bind.begin(), s.skeleton[j].inverse_bind.end());
    }
    skin.inverseBindMatrices = add_accessor(m, ibm.data(), s.skeleton.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                            TINYGLTF_TYPE_MAT4, 64, 0);
    skin.skeleton = 0;
    m.skins.push_back(skin);
    mesh_node.skin = 0;
  }
  m.nodes.push_back(mesh_node);
  scene.nodes.push_back(int(m.nodes.size() - 1));
  m.scenes.push_back(scene);
  m.defaultScene = 0;
}

// The joints' rotation channels as one linear animation.
void export_animation(tinygltf::Model& m, const std::string& name,
                      const std::vector<ExportRotation>& rotations) {
  if (rotations.empty()) return;
  tinygltf::Animation anim;
  anim.name = name;
  for (const ExportRotation& r : rotations) {
    const float t0 = r.times.empty() ? 0 : r.times.front(), t1 = r.times.empty() ? 0 : r.times.back();
    tinygltf::AnimationSampler sampler;
    sampler.input = add_accessor(m, r.times.data(), r.times.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                 TINYGLTF_TYPE_SCALAR, 4, 0, {t0}, {t1});
    sampler.output = add_accessor(m, r.rotations.data(), r.rotations.size() / 4,
                                  TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 16, 0);
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = int(anim.samplers.size() - 1);
    channel.target_node = r.joint;
    channel.target_path = "rotation";
    anim.channels.push_back(channel);
  }
  m.animations.push_back(anim);
}

}  // namespace

Status write_glb(const std::string& path, const ExportScene& s) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "wrinkles demo";
  m.buffers.resize(1);
  tinygltf::Mesh mesh;
  mesh.name = s.mesh_name;
  mesh.primitives.push_back(export_primitive(m, s));
  m.meshes.push_back(mesh);
  export_nodes(m, s);
  export_animation(m, s.animation_name, s.rotations);
  for (const ExportAnimation& a : s.more_animations) export_animation(m, a.name, a.rotations);
  std::ostringstream bytes;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, bytes, false, true))
    return Status::failure(Result::io_error, path + ": tinygltf could not write the scene");
  const std::string data = bytes.str();
  AtomicFile out(path);
  if (!out.ok()) return out.error();
  if (std::fwrite(data.data(), 1, data.size(), out.file()) != data.size())
    return Status::failure(Result::io_error, path + ": write failed (" + std::strerror(errno) + ")");
  return out.commit();
}

}  // namespace wr::io
