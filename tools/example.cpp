// `wrinkles example`: builds the procedural sleeve (a tube with a UV seam, two bones), bends it at the
// elbow and prints what the dynamic wrinkle weights look like.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "commands.h"
#include "wrinkles/procedural.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr::tools {
namespace {

bool parse_smoothing(const char* s, Smoothing& out) {
  for (Smoothing m : {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index})
    if (!std::strcmp(s, to_string(m))) return out = m, true;
  return false;
}

bool parse_number(const char* s, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

}  // namespace

int example(int argc, char** argv) {
  double bend = 90.0, threads = 2.0, rings = 64.0, segments = 48.0;
  Smoothing smoothing = Smoothing::angle;
  for (int i = 0; i < argc; ++i) {
    const char* a = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    auto need = [&](const char* what) {
      if (!value) std::fprintf(stderr, "wrinkles example: %s needs a value\n", what);
      return value != nullptr;
    };
    if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      std::printf(
          "usage: wrinkles example [--bend DEGREES] [--smoothing angle|uniform|none|vertex-index]\n"
          "                        [--rings N] [--segments N] [--threads N]\n"
          "Bends a built-in sleeve (a tube with a UV seam) at the elbow and prints its dynamic\n"
          "wrinkle weights: s > 0 compress (inner elbow), s < 0 stretch (outer elbow).\n"
          "Defaults: --bend 90 --smoothing angle --rings 64 --segments 48 --threads 2\n");
      return 0;
    } else if (!std::strcmp(a, "--bend")) {
      if (!need(a)) return 2;
      if (!parse_number(value, -170.0, 170.0, bend)) {
        std::fprintf(stderr, "wrinkles example: --bend must be a number of degrees in [-170, 170], got '%s'\n", value);
        return 2;
      }
      ++i;
    } else if (!std::strcmp(a, "--smoothing")) {
      if (!need(a)) return 2;
      if (!parse_smoothing(value, smoothing)) {
        std::fprintf(stderr, "wrinkles example: --smoothing must be angle, uniform, none or vertex-index, got '%s'\n", value);
        return 2;
      }
      ++i;
    } else if (!std::strcmp(a, "--rings") || !std::strcmp(a, "--segments") || !std::strcmp(a, "--threads")) {
      if (!need(a)) return 2;
      double& target = a[2] == 'r' ? rings : a[2] == 's' ? segments : threads;
      const double lo = a[2] == 'r' ? 2 : a[2] == 's' ? 3 : 1;
      if (!parse_number(value, lo, 4096, target) || target != std::floor(target)) {
        std::fprintf(stderr, "wrinkles example: %s must be a whole number in [%g, 4096], got '%s'\n", a, lo, value);
        return 2;
      }
      ++i;
    } else {
      std::fprintf(stderr, "wrinkles example: unknown option '%s' (try --help)\n", a);
      return 2;
    }
  }

  const TubeMesh tube = make_tube({.rings = uint32_t(rings), .segments = uint32_t(segments)});
  Topology topology;
  const TopologyStatus status = build_topology(topology, tube.indices, tube.positions.data(),
                                               tube.vertex_count(), 0, {.smoothing = smoothing});
  if (!status) {
    std::fprintf(stderr, "wrinkles example: %s\n", to_string(status.error));
    return 1;
  }
  std::vector<float> deformed(tube.positions.size()), weights(tube.vertex_count());
  bend_tube(deformed.data(), tube, float(bend));
  ThreadPool pool{unsigned(threads)};
  WeightScratch scratch(topology, pool.size());
  const auto t0 = std::chrono::steady_clock::now();
  const FrameStats stats = compute_weights(weights, {}, topology, deformed.data(), 0, {}, scratch, &pool);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // Summaries: the whole sleeve, the inner (-Z) and outer (+Z) elbow at mid-length, the seam.
  double lo = 1, hi = -1, mean = 0, inner = 0, outer = 0, seam_gap = 0;
  size_t n_inner = 0, n_outer = 0;
  for (size_t v = 0; v < weights.size(); ++v) {
    lo = std::min<double>(lo, weights[v]), hi = std::max<double>(hi, weights[v]), mean += weights[v];
    const float y = tube.positions[3 * v + 1], z = tube.positions[3 * v + 2];
    if (std::fabs(y - 0.5f * tube.length) < 0.05f * tube.length) {
      if (z < -0.09f) inner += weights[v], ++n_inner;
      if (z > 0.09f) outer += weights[v], ++n_outer;
    }
  }
  for (uint32_t r = 0; r < tube.rings; ++r)
    seam_gap = std::max<double>(seam_gap, std::fabs(weights[tube.vertex(r, 0)] - weights[tube.vertex(r, tube.segments)]));
  mean /= double(weights.size());

  std::printf("wrinkles example: a sleeve bent %g degrees at the elbow, smoothing '%s'\n", bend, to_string(smoothing));
  std::printf("  mesh      %zu vertices, %zu triangles, %zu points, %zu seam vertices\n", topology.vertex_count(),
              topology.face_count(), topology.point_count(), topology.seam_vertex_count());
  std::printf("  weights   min %+.4f  max %+.4f  mean %+.4f   (s > 0 compress, s < 0 stretch)\n", lo, hi, mean);
  std::printf("  elbow     inner (-Z) mean %+.4f over %zu vertices, outer (+Z) mean %+.4f over %zu\n",
              n_inner ? inner / double(n_inner) : 0.0, n_inner, n_outer ? outer / double(n_outer) : 0.0, n_outer);
  std::printf("  UV seam   largest weight difference between seam twins %.3g%s\n", seam_gap,
              smoothing == Smoothing::vertex_index ? " (vertex-index mode splits the seam)" : "");
  std::printf("  frame     %.3f ms on %u thread(s); %zu skipped faces, %zu non-finite positions\n", ms, pool.size(),
              stats.skipped_faces, stats.nonfinite_positions);
  return 0;
}

}  // namespace wr::tools
