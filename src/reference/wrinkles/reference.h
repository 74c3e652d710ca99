// The naive reference: the talk done literally (and the options beyond it, reference_strain), used as
// the oracle in tests and as the baseline in wrinkles_bench. Per frame it recomputes both triangle areas and the corner angles (acos), scatters
// weight * angle into an accumulator and angle into a counter per point (the additive-blend target of
// the talk's geometry shader), then divides. Double precision throughout. It shares nothing with the
// optimised path but the headers' enums and finish_weight(): its point ids come from an ordered map
// (exact) or a sort-and-sweep (tolerance), not from welding.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "wrinkles/strain.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr {

struct ReferenceMesh {
  std::vector<uint32_t> indices;
  std::vector<double> rest;          // 3 per vertex
  std::vector<uint32_t> group;       // per vertex: the group its corners accumulate into
  std::vector<uint32_t> first_face;  // `none` mode: first non-degenerate face using the vertex
  std::vector<uint32_t> point;       // per vertex: its point (by rest position), whatever the mode
  size_t group_count = 0, point_count = 0;
  Smoothing smoothing = Smoothing::angle;
};

// Indices must already be valid (the reference does not validate; the tests build the optimised
// topology first, which does).
ReferenceMesh make_reference_mesh(std::span<const uint32_t> indices, const float* rest_positions,
                                  size_t vertex_count, size_t stride, Smoothing smoothing,
                                  float weld_epsilon = 0.0f);

// Same contract as compute_weights(), single-threaded; allocates its accumulators every call,
// like a literal implementation would.
FrameStats reference_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                             const ReferenceMesh& mesh, const float* deformed, size_t stride,
                             const WeightParams& params);

// The options beyond the talk, literally and in double (the definition's "Beyond the talk"): the
// area, edge or directional measure, `iterations` rounds of face mean and corner-weighted average,
// the gains, the power, temporal smoothing (`state` holds y per value; empty starts a history) and
// the bias, then the clamp. `uvs` (2 per vertex) is read by the directional measure only; `out` has
// one value per vertex, or (s_u, s_v) per vertex for directional.
void reference_strain(std::span<float> out, const ReferenceMesh& mesh, const float* uvs,
                      const float* deformed, const WeightParams& params, const StrainOptions& options,
                      std::vector<double>& state, double dt);

}  // namespace wr
