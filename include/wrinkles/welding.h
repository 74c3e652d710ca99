// Point ids: which vertices are "the same point" of the surface (docs/definition.md, "Point ids"; the talk's
// "perfect spatial hash vertex ID"). Two vertices share a point iff their rest positions are equal,
// whatever their other attributes (UVs, normals, material), so UV seams do not split a point.
#pragma once

#include <cstddef>
#include <cstdint>

namespace wr {

// Writes point_ids[v] for every vertex v < vertex_count and returns the number of points.
// Points are numbered 0..count-1 in order of their first vertex (the point of vertex 0 is 0).
//
// positions: vertex_count float3 rest positions, `stride` bytes apart (0 = packed, 12 bytes).
// epsilon == 0 (the default): exact equality of the three floats. -0 equals +0; a position with a NaN
//   component never matches any other vertex (not even a bitwise copy of itself); infinities match
//   equal infinities. Done with meshoptimizer's meshopt_generateVertexRemap on canonical keys.
// epsilon > 0: vertices whose positions are within Euclidean distance epsilon are welded, and welding
//   is transitive (a chain of close pairs is one point), which makes the result independent of vertex
//   order. A hash grid of cell size 2 epsilon with the 27 neighbouring cells searched, so pairs that
//   straddle a cell boundary are never missed. Non-finite positions are never welded.
// Requires epsilon >= 0 and finite (asserted); point_ids holds vertex_count entries.
size_t weld_points(uint32_t* point_ids, const float* positions, size_t vertex_count, size_t stride,
                   float epsilon = 0.0f);

}  // namespace wr
