// The talk, literally (see reference.h). Deliberately simple and slow: it is the oracle.
#include "wrinkles/reference.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

namespace wr {
namespace {

struct V3 {
  double x, y, z;
};
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double len(V3 a) { return std::sqrt(dot(a, a)); }

V3 load(const float* base, size_t stride, uint32_t v) {
  const float* p = reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + size_t(v) * stride);
  return {p[0], p[1], p[2]};
}
bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// The definition's sliver rule, as written there: height 2A / (longest edge) below 2^-16 times the
// largest absolute rest coordinate of the three corners.
bool is_sliver(V3 a, V3 b, V3 c, double area) {
  const double longest = std::max({len(sub(b, a)), len(sub(c, b)), len(sub(a, c))});
  double largest = 0.0;
  for (const V3& p : {a, b, c}) largest = std::max({largest, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  return 2.0 * area / longest < largest / 65536.0;
}

// Corner angle as the talk's shader would: acos of the normalised dot product, every frame.
double corner_angle(V3 at, V3 u, V3 v) {
  const V3 a = sub(u, at), b = sub(v, at);
  return std::acos(std::clamp(dot(a, b) / (len(a) * len(b)), -1.0, 1.0));
}

uint32_t root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v];
  return v;
}

}  // namespace

ReferenceMesh make_reference_mesh(std::span<const uint32_t> indices, const float* rest_positions,
                                  size_t vertex_count, size_t stride, Smoothing smoothing,
                                  float weld_epsilon) {
  if (stride == 0) stride = 3 * sizeof(float);
  ReferenceMesh m;
  m.indices.assign(indices.begin(), indices.end());
  m.smoothing = smoothing;
  m.rest.resize(3 * vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const V3 p = load(rest_positions, stride, uint32_t(v));
    m.rest[3 * v] = p.x;
    m.rest[3 * v + 1] = p.y;
    m.rest[3 * v + 2] = p.z;
  }

  // Point ids, independently of welding.cpp: union-find over pairs found by an ordered map (exact)
  // or by sorting on x and sweeping (tolerance).
  std::vector<uint32_t> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0u);
  auto unite = [&](uint32_t a, uint32_t b) {
    a = root(parent, a);
    b = root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::vector<uint32_t> finite_vertices;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const V3 p = load(rest_positions, stride, v);
    if (!std::isnan(p.x) && !std::isnan(p.y) && !std::isnan(p.z)) finite_vertices.push_back(v);
  }
  if (weld_epsilon == 0.0f) {
    std::map<std::tuple<double, double, double>, uint32_t> first;  // -0.0 == +0.0 as doubles
    for (uint32_t v : finite_vertices) {
      const V3 p = load(rest_positions, stride, v);
      auto [it, inserted] = first.emplace(std::make_tuple(p.x, p.y, p.z), v);
      if (!inserted) unite(it->second, v);
    }
  } else {
    std::erase_if(finite_vertices, [&](uint32_t v) { return !finite(load(rest_positions, stride, v)); });
    std::sort(finite_vertices.begin(), finite_vertices.end(), [&](uint32_t a, uint32_t b) {
      return load(rest_positions, stride, a).x < load(rest_positions, stride, b).x;
    });
    const double eps = weld_epsilon;
    for (size_t i = 0; i < finite_vertices.size(); ++i) {
      const V3 p = load(rest_positions, stride, finite_vertices[i]);
      for (size_t j = i + 1; j < finite_vertices.size(); ++j) {
        const V3 q = load(rest_positions, stride, finite_vertices[j]);
        if (q.x - p.x > eps) break;
        const V3 d = sub(p, q);
        if (dot(d, d) <= eps * eps) unite(finite_vertices[i], finite_vertices[j]);
      }
    }
  }
  m.point.resize(vertex_count);
  std::vector<uint32_t> point_id(vertex_count, ~0u);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const uint32_t r = root(parent, v);
    if (point_id[r] == ~0u) point_id[r] = uint32_t(m.point_count++);
    m.point[v] = point_id[r];
  }
  const bool by_point = smoothing == Smoothing::angle || smoothing == Smoothing::uniform;
  m.group.resize(vertex_count);
  std::vector<uint32_t> id(vertex_count, ~0u);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (!by_point) {
      m.group[v] = v;
      continue;
    }
    const uint32_t r = root(parent, v);
    if (id[r] == ~0u) id[r] = uint32_t(m.group_count++);
    m.group[v] = id[r];
  }
  if (!by_point) m.group_count = vertex_count;

  m.first_face.assign(vertex_count, ~0u);
  for (size_t f = 0; f * 3 < indices.size(); ++f) {
    const V3 a = load(rest_positions, stride, indices[3 * f]),
             b = load(rest_positions, stride, indices[3 * f + 1]),
             c = load(rest_positions, stride, indices[3 * f + 2]);
    const double area = 0.5 * len(cross(sub(b, a), sub(c, a)));
    if (!(std::isfinite(area) && area >= double(FLT_MIN)) || is_sliver(a, b, c, area)) continue;
    for (int k = 0; k < 3; ++k)
      if (m.first_face[indices[3 * f + k]] == ~0u) m.first_face[indices[3 * f + k]] = uint32_t(f);
  }
  return m;
}

FrameStats reference_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                             const ReferenceMesh& m, const float* deformed, size_t stride,
                             const WeightParams& params) {
  if (stride == 0) stride = 3 * sizeof(float);
  const size_t vertex_count = m.group.size(), face_count = m.indices.size() / 3;
  FrameStats stats;
  std::vector<double> accumulator(m.group_count, 0.0), counter(m.group_count, 0.0);
  std::vector<double> face(face_count, 0.0);
  std::vector<unsigned char> contributed(face_count, 0);
  for (size_t f = 0; f < face_count; ++f) {
    const uint32_t i0 = m.indices[3 * f], i1 = m.indices[3 * f + 1], i2 = m.indices[3 * f + 2];
    const V3 r0{m.rest[3 * i0], m.rest[3 * i0 + 1], m.rest[3 * i0 + 2]};
    const V3 r1{m.rest[3 * i1], m.rest[3 * i1 + 1], m.rest[3 * i1 + 2]};
    const V3 r2{m.rest[3 * i2], m.rest[3 * i2 + 1], m.rest[3 * i2 + 2]};
    const V3 d0 = load(deformed, stride, i0), d1 = load(deformed, stride, i1),
             d2 = load(deformed, stride, i2);
    // Object-space and skinned areas, as in the talk's geometry shader.
    const double area_rest = 0.5 * len(cross(sub(r1, r0), sub(r2, r0)));
    const double area_now = 0.5 * len(cross(sub(d1, d0), sub(d2, d0)));
    const bool degenerate = !(std::isfinite(area_rest) && area_rest >= double(FLT_MIN));
    const bool sliver = !degenerate && is_sliver(r0, r1, r2, area_rest);
    stats.degenerate_faces += degenerate;
    stats.ill_conditioned_faces += sliver;
    if (degenerate || sliver || !finite(d0) || !finite(d1) || !finite(d2)) {
      ++stats.skipped_faces;
      continue;
    }
    const double weight = std::clamp((area_rest - area_now) / area_rest, -1.0, 1.0);
    face[f] = weight;
    contributed[f] = 1;
    const double theta[3] = {corner_angle(r0, r1, r2), corner_angle(r1, r2, r0), corner_angle(r2, r0, r1)};
    for (int c = 0; c < 3; ++c) {
      const double corner = m.smoothing == Smoothing::uniform ? 1.0 : theta[c];
      const uint32_t g = m.group[m.indices[3 * f + c]];
      accumulator[g] += corner * weight;  // RGB += weight * corner weight (additive blending)
      counter[g] += corner;               // A += corner weight
    }
  }
  for (size_t v = 0; v < vertex_count; ++v) {
    double s = 0.0;
    if (m.smoothing == Smoothing::none) {
      const uint32_t f = m.first_face[v];
      s = f != ~0u && contributed[f] ? face[f] : 0.0;
    } else {
      const uint32_t g = m.group[v];
      s = counter[g] > 0.0 ? accumulator[g] / counter[g] : 0.0;
    }
    const float bias =
        params.bias
            ? *reinterpret_cast<const float*>(reinterpret_cast<const char*>(params.bias) +
                                              v * (params.bias_stride ? params.bias_stride : sizeof(float)))
            : 0.0f;
    vertex_weights[v] = finish_weight(float(s), params.gain_stretch, params.gain_compress, bias);
    if (!finite(load(deformed, stride, uint32_t(v)))) ++stats.nonfinite_positions;
  }
  for (size_t f = 0; f < face_weights.size(); ++f) face_weights[f] = float(face[f]);
  return stats;
}

namespace {

V3 rest_of(const ReferenceMesh& m, uint32_t v) {
  return {m.rest[3 * v], m.rest[3 * v + 1], m.rest[3 * v + 2]};
}

// Whether face f gives weights at all: finite rest area of at least FLT_MIN, and not a sliver.
bool counts_at_rest(const ReferenceMesh& m, size_t f) {
  const V3 a = rest_of(m, m.indices[3 * f]), b = rest_of(m, m.indices[3 * f + 1]),
           c = rest_of(m, m.indices[3 * f + 2]);
  const double area = 0.5 * len(cross(sub(b, a), sub(c, a)));
  return std::isfinite(area) && area >= double(FLT_MIN) && !is_sliver(a, b, c, area);
}

// Each corner's weight in its vertex's group: the rest angle (acos), 1 for `uniform`, and for `none`
// 1 on the corner of the vertex's first face, else 0; 0 on faces that do not count at rest.
std::vector<double> corner_weights(const ReferenceMesh& m) {
  std::vector<double> w(m.indices.size(), 0.0);
  for (size_t f = 0; 3 * f < m.indices.size(); ++f) {
    if (!counts_at_rest(m, f)) continue;
    for (size_t c = 0; c < 3; ++c) {
      const uint32_t v = m.indices[3 * f + c];
      if (m.smoothing == Smoothing::none)
        w[3 * f + c] = m.first_face[v] == f ? 1.0 : 0.0;
      else if (m.smoothing == Smoothing::uniform)
        w[3 * f + c] = 1.0;
      else
        w[3 * f + c] = corner_angle(rest_of(m, v), rest_of(m, m.indices[3 * f + (c + 1) % 3]),
                                    rest_of(m, m.indices[3 * f + (c + 2) % 3]));
    }
  }
  return w;
}

// Per vertex, sum(w * value(face)) / sum(w) over its group's corners whose face `counts` (0 where
// none does).
std::vector<double> group_average(const ReferenceMesh& m, const std::vector<double>& w,
                                  const std::vector<double>& face_value, const std::vector<bool>& counts) {
  std::vector<double> sum(m.group_count, 0.0), den(m.group_count, 0.0);
  for (size_t k = 0; k < m.indices.size(); ++k) {
    if (!counts[k / 3]) continue;
    const uint32_t g = m.group[m.indices[k]];
    sum[g] += w[k] * face_value[k / 3];
    den[g] += w[k];
  }
  std::vector<double> out(m.group.size(), 0.0);
  for (size_t v = 0; v < out.size(); ++v)
    out[v] = den[m.group[v]] > 0 ? sum[m.group[v]] / den[m.group[v]] : 0.0;
  return out;
}

}  // namespace

void reference_strain(std::span<float> out, const ReferenceMesh& m, const float* uvs, const float* deformed,
                      const WeightParams& params, const StrainOptions& o, std::vector<double>& state,
                      double dt) {
  const size_t V = m.group.size(), F = m.indices.size() / 3;
  const size_t C = o.measure == Measure::directional ? 2 : 1;
  std::vector<std::vector<double>> value(C);  // per channel, per vertex
  const std::vector<double> w = corner_weights(m);
  if (o.measure == Measure::area) {
    std::vector<float> plain(V);
    reference_weights(plain, {}, m, deformed, 0, {});
    value[0].assign(plain.begin(), plain.end());
  } else if (o.measure == Measure::edge) {
    // Groups: points, or vertices in `vertex-index` mode; each at its lowest vertex's position.
    const bool by_vertex = m.smoothing == Smoothing::vertex_index;
    const size_t G = by_vertex ? V : m.point_count;
    auto group_of = [&](uint32_t v) { return by_vertex ? v : m.point[v]; };
    std::vector<uint32_t> rep(G, ~0u);
    for (uint32_t v = 0; v < V; ++v) rep[group_of(v)] = std::min(rep[group_of(v)], v);
    std::map<std::pair<uint32_t, uint32_t>, bool> edges;  // (lower group, higher group)
    for (size_t k = 0; k < m.indices.size(); ++k) {
      const uint32_t a = group_of(m.indices[k]), b = group_of(m.indices[k - k % 3 + (k + 1) % 3]);
      if (a != b) edges[{std::min(a, b), std::max(a, b)}] = true;
    }
    std::vector<double> sum(G, 0.0), count(G, 0.0);
    for (const auto& [e, unused] : edges) {
      const double l = len(sub(rest_of(m, rep[e.first]), rest_of(m, rep[e.second])));
      const double now = len(sub(load(deformed, 12, rep[e.first]), load(deformed, 12, rep[e.second])));
      if (!(l > 0) || !std::isfinite(l) || !std::isfinite(now)) continue;
      const double s = std::clamp((l - now) / l, -1.0, 1.0);
      for (uint32_t g : {e.first, e.second}) sum[g] += s, count[g] += 1;
    }
    value[0].resize(V);
    for (uint32_t v = 0; v < V; ++v) {
      const uint32_t g = group_of(v);
      value[0][v] = count[g] > 0 ? sum[g] / count[g] : 0.0;
    }
  } else {
    // Per face the UV tangents T = dP/du and B = dP/dv at rest and now, from the same UVs.
    std::vector<double> su(F, 0.0), sv(F, 0.0);
    std::vector<bool> counts(F, false);
    for (size_t f = 0; f < F; ++f) {
      if (!counts_at_rest(m, f)) continue;
      const uint32_t i0 = m.indices[3 * f], i1 = m.indices[3 * f + 1], i2 = m.indices[3 * f + 2];
      const double du1 = double(uvs[2 * i1]) - uvs[2 * i0], dv1 = double(uvs[2 * i1 + 1]) - uvs[2 * i0 + 1];
      const double du2 = double(uvs[2 * i2]) - uvs[2 * i0], dv2 = double(uvs[2 * i2 + 1]) - uvs[2 * i0 + 1];
      const double det = du1 * dv2 - du2 * dv1;
      if (!std::isfinite(det) || std::fabs(det) < 1e-30) continue;
      // P(u, v) linear over the face: [e1 e2] = [T B] [du1 du2; dv1 dv2], so [T B] = [e1 e2] inverse.
      auto tangents = [&](V3 p0, V3 p1, V3 p2, V3& T, V3& B) {
        const V3 e1 = sub(p1, p0), e2 = sub(p2, p0);
        T = {(e1.x * dv2 - e2.x * dv1) / det, (e1.y * dv2 - e2.y * dv1) / det,
             (e1.z * dv2 - e2.z * dv1) / det};
        B = {(e2.x * du1 - e1.x * du2) / det, (e2.y * du1 - e1.y * du2) / det,
             (e2.z * du1 - e1.z * du2) / det};
      };
      V3 T, B, Tn, Bn;
      tangents(rest_of(m, i0), rest_of(m, i1), rest_of(m, i2), T, B);
      tangents(load(deformed, 12, i0), load(deformed, 12, i1), load(deformed, 12, i2), Tn, Bn);
      if (!(len(T) > 0 && len(B) > 0) || !std::isfinite(len(Tn)) || !std::isfinite(len(Bn))) continue;
      su[f] = std::clamp(1.0 - len(Tn) / len(T), -1.0, 1.0);
      sv[f] = std::clamp(1.0 - len(Bn) / len(B), -1.0, 1.0);
      counts[f] = true;
    }
    value[0] = group_average(m, w, su, counts);
    value[1] = group_average(m, w, sv, counts);
  }
  // Iterations: each face the mean of its corners' values, each vertex the corner-weighted average of
  // its group's faces (every face that counts at rest, dropped this frame or not).
  std::vector<bool> at_rest(F);
  for (size_t f = 0; f < F; ++f) at_rest[f] = counts_at_rest(m, f);
  for (uint32_t n = 0; n < o.iterations; ++n)
    for (size_t c = 0; c < C; ++c) {
      std::vector<double> face(F);
      for (size_t f = 0; f < F; ++f)
        face[f] =
            (value[c][m.indices[3 * f]] + value[c][m.indices[3 * f + 1]] + value[c][m.indices[3 * f + 2]]) /
            3;
      value[c] = group_average(m, w, face, at_rest);
    }
  const bool first = state.empty();
  state.resize(C * V, 0.0);
  for (size_t v = 0; v < V; ++v)
    for (size_t c = 0; c < C; ++c) {
      const double s = value[c][v];
      double y = (s < 0 ? params.gain_stretch : params.gain_compress) * s;
      y = std::copysign(std::pow(std::fabs(y), double(o.power)), y);
      if (o.temporal()) {
        double& prev = state[C * v + c];
        if (!first) {
          const double tau = std::fabs(y) > std::fabs(prev) ? o.attack : o.release;
          y = prev + (tau > 0 ? 1 - std::exp(-dt / tau) : 1.0) * (y - prev);
        }
        prev = y;
      }
      const double bias = params.bias ? params.bias[v] : 0.0;
      out[C * v + c] = float(std::clamp(y + bias, -1.0, 1.0));
    }
}

}  // namespace wr
