// Procedural test geometry: a tube with a UV seam, bent at an elbow by two-bone linear blend
// skinning. Used by `wrinkles example`, the tests and wrinkles_bench.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace wr {

struct TubeDesc {
  uint32_t rings = 32;     // vertex rings along the length (>= 2)
  uint32_t segments = 24;  // quads around (>= 3)
  float radius = 0.1f;
  float length = 1.0f;  // along +Y, from y = 0
};

struct TubeMesh {
  std::vector<float> positions;       // packed float3; the seam column (45 degrees from -Z, across the
                                      // inner elbow) is duplicated
  std::vector<float> uvs;             // packed float2: u around (0 at the seam, 1 at its twin), v along;
                                      // u = 0.875 is the inner elbow (-Z), u = 0.375 the outer (+Z)
  std::vector<uint32_t> indices;      // 2 * (rings - 1) * segments triangles, counter-clockwise outside
  std::vector<float> forearm_weight;  // per vertex: skin weight of the bone that rotates at the elbow
  uint32_t rings = 0, segments = 0;
  float length = 0.0f;
  size_t vertex_count() const { return positions.size() / 3; }
  // vertex index of (ring, column); column == segments is the seam twin of column 0
  uint32_t vertex(uint32_t ring, uint32_t column) const { return ring * (segments + 1) + column; }
};

TubeMesh make_tube(const TubeDesc& desc);

// Renumbers the vertices and reorders the faces at random (a fixed seed), every per-vertex array with
// them, as an unoptimised export leaves a mesh: the same surface in the worst order. vertex(ring,
// column) no longer applies afterwards; bend_tube does.
void shuffle_tube(TubeMesh& tube, uint32_t seed);

// Bends the tube at half its length by `degrees` about the X axis, the far half swinging towards -Z,
// blending the two bones' transforms by forearm_weight (linear blend skinning).
// out: packed float3, vertex_count entries. Positive angles compress the -Z side (the inner elbow)
// and stretch the +Z side (the outer elbow).
void bend_tube(float* out, const TubeMesh& tube, float degrees);

// The tube's smooth outward normals (radial), packed float3 (for export and rendering).
std::vector<float> tube_normals(const TubeMesh& tube);

}  // namespace wr
