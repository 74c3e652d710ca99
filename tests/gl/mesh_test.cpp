// The GL layer's mesh data (src/gl/mesh.cpp). Tangents computed from the UVs, when a file gives none,
// against Blender's MikkTSpace tangents of the same sleeve (sleeve_tangents.glb, exported with
// TANGENT; assets/blender/make_assets.py): same direction and the same handedness at every vertex;
// through a texture transform, the transformed UVs' tangents.
// The group -> corner lists the GPU gathers over are the topology's.
#include <cmath>

#include "gl_fixture.h"

namespace wr::gl::test {
namespace {

double angle_degrees(const float* a, const float* b) {
  const double d = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2];
  const double la = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]);
  const double lb = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
  return std::acos(std::clamp(d / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST(MeshData, UvTangentsMatchBlendersMikkTSpace) {
  io::Scene scene;
  ASSERT_EQ(io::load_gltf(asset("sleeve_tangents.glb"), scene).message, "");
  const int node = io::deformed_instances(scene).at(0);
  std::vector<std::string> warnings;
  const io::InstanceMesh inst = io::make_instance_mesh(scene, node, io::BiasSource::attribute, warnings);
  Topology topology;
  ASSERT_TRUE(build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
  const MeshData blender = make_mesh_data(scene, inst, topology);  // the file's TANGENT
  for (io::Primitive& p : scene.meshes[size_t(scene.nodes[size_t(node)].mesh)].primitives) {
    ASSERT_FALSE(p.tangents.empty()) << "the asset carries no tangents";
    p.tangents.clear();
  }
  const MeshData ours = make_mesh_data(scene, inst, topology);  // computed from the UVs
  ASSERT_EQ(ours.tangents.size(), blender.tangents.size());
  double worst = 0;
  for (size_t v = 0; v < inst.vertex_count(); ++v) {
    const float* a = &ours.tangents[4 * v];
    const float* b = &blender.tangents[4 * v];
    worst = std::max(worst, angle_degrees(a, b));
    EXPECT_EQ(a[3], b[3]) << "handedness of vertex " << v;
    EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 1.0, 1e-5) << v;
  }
  // A tube's faces around a vertex are alike, so the two weightings (MikkTSpace's angles, ours the
  // UV gradients' sum) give the same direction up to float rounding.
  EXPECT_LT(worst, 0.5) << "largest angle between the tangents, in degrees";
  std::printf("largest angle between our tangents and MikkTSpace's: %.4f degrees\n", worst);
}

// A scene of one node drawing one triangle (0,0,0), (1,0,0), (0,1,0) with UVs (0,0), (1,0), (0,1) in
// TEXCOORD_0 and material 0 (which the test adds).
io::Scene one_triangle(io::Primitive& p) {
  p.vertex_count = 3;
  p.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  p.indices = {0, 1, 2};
  p.uv0 = {0, 0, 1, 0, 0, 1};
  p.material = 0;
  io::Scene scene;
  scene.meshes.emplace_back().primitives.push_back(p);
  scene.nodes.emplace_back().mesh = 0;
  return scene;
}

TEST(MeshData, VertexColoursAndUvSetsFollowTheMaterial) {
  // One quad whose material's base colour texture reads TEXCOORD_1 and whose normal texture reads
  // TEXCOORD_0: uv is set 0 (the maps' set), color_uv set 1; COLOR_0 is the colour, except when it
  // is the painted bias's source (then it is data, and the mesh is white).
  io::Primitive p;
  p.uv1 = {0.5f, 0.5f, 0.75f, 0.5f, 0.5f, 0.75f};
  p.color0 = {0.8f, 0.2f, 0.1f, 1, 0.8f, 0.2f, 0.1f, 1, 0.8f, 0.2f, 0.1f, 1};
  io::Scene scene = one_triangle(p);
  io::Material m;
  m.normal_texture = 0, m.normal_image = 0, m.base_color_texture = 0, m.base_color_image = 0,
  m.base_color_texcoord = 1;
  scene.materials.push_back(m);
  std::vector<std::string> warnings;
  for (io::BiasSource bias : {io::BiasSource::attribute, io::BiasSource::color_r}) {
    const io::InstanceMesh inst = io::make_instance_mesh(scene, 0, bias, warnings);
    Topology topology;
    ASSERT_TRUE(build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
    const MeshData d = make_mesh_data(scene, inst, topology);
    EXPECT_EQ(d.uv, p.uv0);
    EXPECT_EQ(d.color_uv, p.uv1);
    if (bias == io::BiasSource::attribute)
      EXPECT_EQ(d.colors, p.color0);
    else
      EXPECT_TRUE(d.colors.empty());
  }
}

// Tangents computed from the UVs follow the normal texture's KHR_texture_transform, through which the
// normal map is addressed. One triangle (0,0,0), (1,0,0), (0,1,0) with UVs (0,0), (1,0), (0,1) and
// normal +z, worked out on paper:
// - no transform: T = dP/du = +x; the bitangent cross(N, T) = +y runs with dP/dv (down the image),
//   so the handedness is -1;
// - rotation pi/2 (u' = v, v' = -u): T = dP/du' = +y, cross(N, T) = -x = dP/dv': handedness -1;
// - scale (-1, 1) (u' = -u, a mirror): T = -x, cross(N, T) = -y against dP/dv' = +y: handedness +1.
TEST(MeshData, TangentsFollowTheNormalTexturesTransform) {
  io::Primitive p;
  p.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  io::Scene scene = one_triangle(p);
  scene.materials.emplace_back();
  scene.materials[0].normal_texture = 0;
  scene.materials[0].normal_image = 0;
  const struct {
    float uv[2][3];
    float tangent[4];
  } cases[] = {{{{1, 0, 0}, {0, 1, 0}}, {1, 0, 0, -1}},
               {{{0, 1, 0}, {-1, 0, 0}}, {0, 1, 0, -1}},
               {{{-1, 0, 0}, {0, 1, 0}}, {-1, 0, 0, 1}}};
  std::vector<std::string> warnings;
  for (const auto& c : cases) {
    std::copy(&c.uv[0][0], &c.uv[0][0] + 6, &scene.materials[0].normal_uv[0][0]);
    const io::InstanceMesh inst = io::make_instance_mesh(scene, 0, io::BiasSource::attribute, warnings);
    Topology topology;
    ASSERT_TRUE(build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
    const MeshData d = make_mesh_data(scene, inst, topology);
    ASSERT_EQ(d.tangents.size(), 12u);
    for (size_t v = 0; v < 3; ++v)
      for (size_t k = 0; k < 4; ++k)
        EXPECT_NEAR(d.tangents[4 * v + k], c.tangent[k], 1e-6) << "vertex " << v << " component " << k;
  }
}

TEST(MeshData, GroupCornerListsAreTheTopologysGroups) {
  // By hand: two triangles sharing an edge, vertices 1 and 2 duplicated at the same positions (a
  // seam), so angle smoothing groups them by point.
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 3, 5, 4};
  Topology t;
  ASSERT_TRUE(build_topology(t, indices, rest.data(), 6, 0));
  std::vector<uint32_t> offsets, corners;
  group_corners(t, offsets, corners);
  ASSERT_EQ(offsets.size(), 7u);
  // Points: 0 -> {vertex 0}, 1 -> {1, 3}, 2 -> {2, 4}, 3 -> {5}: corners 0; 1, 3; 2, 5; 4.
  const std::vector<uint32_t> expected_offsets = {0, 1, 3, 5, 6, 6, 6};
  const std::vector<uint32_t> expected_corners = {0, 1, 3, 2, 5, 4};
  EXPECT_EQ(offsets, expected_offsets);
  EXPECT_EQ(corners, expected_corners);
}

}  // namespace
}  // namespace wr::gl::test
