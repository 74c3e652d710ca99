// A glTF mesh instance (a node with a mesh) as one welded surface for the dynamic-wrinkle core: all
// primitives of the mesh concatenated, so material splits do not split a point.
#pragma once

#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/names.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr::io {

// Where the painted rest-pose bias comes from; the rig's dynamic.bias.
enum class BiasSource : uint8_t {
  attribute,  // the default: the _WRINKLE_BIAS attribute where a primitive has one, else 0
  none,       // no bias, even where the file has one
  color_r,
  color_g,
  color_b,
  color_a,  // 2c - 1 of a COLOR_0 channel
};
inline constexpr NamedValue<BiasSource> kBiasSourceNames[] = {
    {BiasSource::attribute, "attribute"}, {BiasSource::none, "none"},
    {BiasSource::color_r, "color.r"},     {BiasSource::color_g, "color.g"},
    {BiasSource::color_b, "color.b"},     {BiasSource::color_a, "color.a"}};  // names.h
constexpr std::span<const NamedValue<BiasSource>> name_table(BiasSource) { return kBiasSourceNames; }

struct InstanceMesh {
  int node = -1;
  std::vector<uint32_t> first_vertex;  // of each primitive in the concatenation, plus the total
  std::vector<float> rest;             // packed float3
  std::vector<uint32_t> indices;       // triangles, in concatenated vertex numbers
  std::vector<float> bias;             // per vertex, or empty (no bias)
  BiasSource bias_source =
      BiasSource::attribute;  // where `bias` came from (a COLOR_0 channel is then not a colour)
  size_t vertex_count() const { return rest.size() / 3; }
};

// The instance of mesh node `node`; warnings (e.g. a missing colour channel) are appended. With
// BiasSource::none, `bias` is empty.
InstanceMesh make_instance_mesh(const Scene& scene, int node, BiasSource bias,
                                std::vector<std::string>& warnings);

// The instance's UVs as its texture-space data is read (each primitive's material's map set and
// KHR_texture_transform: Material::map_uv; TEXCOORD_0 untransformed without a material), packed
// float2 in its vertex order (what the directional measure reads, strain.h); empty when some
// primitive lacks that set.
std::vector<float> instance_uvs(const Scene& scene, const InstanceMesh& instance);

// The instance's vertices in the file's order: entry k, primitive by primitive with each primitive's
// vertices as the file numbers them, is the instance vertex that holds file vertex k (first_vertex[p]
// + j for vertex j of primitive p). The identity where load_gltf kept the file's order
// (Primitive::file_vertex). An output in the file's order reads instance vertex file_order[k] at row k.
std::vector<uint32_t> file_order(const Scene& scene, const InstanceMesh& instance);

// Concatenates deform_instance()'s per-primitive positions in the instance's order.
void concatenate(const std::vector<std::vector<float>>& per_primitive, std::vector<float>& out);

}  // namespace wr::io
