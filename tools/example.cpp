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
#include "wrinkles/io/png.h"
#include "cli.h"
#include "heat_map.h"
#include "wrinkles/procedural.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr::tools {
namespace {

bool parse_number(const char* s, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

// The sleeve's elbow unrolled in UV space (u across, v from 0.2 to 0.8 up), one band per smoothing mode (angle,
// uniform, none, vertex-index from top to bottom). u runs from 0.5 to 1.5, wrapping, so the UV seam
// (u = 0 = 1) is the vertical line in the middle of each band: smooth where points are welded, a
// visible step in vertex-index mode.
std::string write_heatmap(const std::string& path, const TubeMesh& tube, const std::vector<float>& deformed,
                          uint32_t width, uint32_t band_height, unsigned threads) {
  const Smoothing modes[4] = {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index};
  const uint32_t gap = 4, height = 4 * band_height + 3 * gap;
  io::Image img{width, height, 3, 8, std::vector<uint8_t>(size_t(width) * height * 3, 40)};
  ThreadPool pool{threads};
  for (int m = 0; m < 4; ++m) {
    Topology topology;
    if (Status s = build_topology(topology, tube.indices, tube.positions.data(), tube.vertex_count(), 0,
                                  {.smoothing = modes[m]});
        !s)
      return s.message;
    WeightScratch scratch(topology, pool.size());
    std::vector<float> vertex(tube.vertex_count()), face(topology.face_count());
    compute_weights(vertex, face, topology, deformed.data(), 0, {}, scratch, &pool);
    const uint32_t top = uint32_t(m) * (band_height + gap);
    for (size_t f = 0; f < topology.face_count(); ++f) {
      const uint32_t* t = &tube.indices[3 * f];
      for (float shift : {-0.5f, 0.5f}) {  // draw at u - 0.5 and u + 0.5: the band shows u in [0.5, 1.5)
        float px[3], py[3], w[3];
        for (int c = 0; c < 3; ++c) {
          px[c] = (tube.uvs[2 * t[c]] + shift) * float(width);
          // v from 0.2 to 0.8 fills the band: the elbow, where the sleeve bends.
          py[c] = float(top) + (0.8f - tube.uvs[2 * t[c] + 1]) / 0.6f * float(band_height - 1);
          w[c] = modes[m] == Smoothing::none ? face[f] : vertex[t[c]];
        }
        const float area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
        if (std::fabs(area) < 1e-12f) continue;
        const int x0 = std::max(0, int(std::floor(std::min({px[0], px[1], px[2]})))),
                  x1 = std::min(int(width) - 1, int(std::ceil(std::max({px[0], px[1], px[2]}))));
        const int y0 = std::max(int(top), int(std::floor(std::min({py[0], py[1], py[2]})))),
                  y1 = std::min(int(top + band_height) - 1, int(std::ceil(std::max({py[0], py[1], py[2]}))));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const float qx = float(x) + 0.5f, qy = float(y) + 0.5f;
            const float b0 = ((px[1] - qx) * (py[2] - qy) - (px[2] - qx) * (py[1] - qy)) / area;
            const float b1 = ((px[2] - qx) * (py[0] - qy) - (px[0] - qx) * (py[2] - qy)) / area;
            const float b2 = 1.0f - b0 - b1;
            if (b0 < -1e-4f || b1 < -1e-4f || b2 < -1e-4f) continue;
            diverging(b0 * w[0] + b1 * w[1] + b2 * w[2], &img.pixels[(size_t(y) * width + size_t(x)) * 3]);
          }
      }
    }
  }
  return io::write_png(path, img.view()).message;
}

// Summaries: the whole sleeve, the inner (-Z) and outer (+Z) elbow at mid-length, the seam.
void print_summary(const TubeMesh& tube, const Topology& topology, const std::vector<float>& weights,
                   const FrameStats& stats, Smoothing smoothing, double bend, double ms, unsigned threads) {
  double lo = 1, hi = -1, mean = 0, inner = 0, outer = 0, seam_gap = 0;
  size_t n_inner = 0, n_outer = 0;
  for (size_t v = 0; v < weights.size(); ++v) {
    lo = std::min<double>(lo, weights[v]);
    hi = std::max<double>(hi, weights[v]);
    mean += weights[v];
    const float y = tube.positions[3 * v + 1], z = tube.positions[3 * v + 2];
    if (std::fabs(y - 0.5f * tube.length) < 0.05f * tube.length) {
      if (z < -0.09f) {
        inner += weights[v];
        ++n_inner;
      }
      if (z > 0.09f) {
        outer += weights[v];
        ++n_outer;
      }
    }
  }
  for (uint32_t r = 0; r < tube.rings; ++r)
    seam_gap = std::max<double>(
        seam_gap, std::fabs(weights[tube.vertex(r, 0)] - weights[tube.vertex(r, tube.segments)]));
  mean /= double(weights.size());

  std::printf("wrinkles example: a sleeve bent %g degrees at the elbow, smoothing '%s'\n", bend,
              to_string(smoothing));
  std::printf("  mesh      %zu vertices, %zu triangles, %zu points, %zu seam vertices\n",
              topology.vertex_count(), topology.face_count(), topology.point_count(),
              topology.seam_vertex_count());
  std::printf("  weights   min %+.4f  max %+.4f  mean %+.4f   (s > 0 compress, s < 0 stretch)\n", lo, hi,
              mean);
  std::printf("  elbow     inner (-Z) mean %+.4f over %zu vertices, outer (+Z) mean %+.4f over %zu\n",
              n_inner ? inner / double(n_inner) : 0.0, n_inner, n_outer ? outer / double(n_outer) : 0.0,
              n_outer);
  std::printf("  UV seam   largest weight difference between seam twins %.3g%s\n", seam_gap,
              smoothing == Smoothing::vertex_index ? " (vertex-index mode splits the seam)" : "");
  std::printf("  frame     %.3f ms on %u thread(s); %zu skipped faces, %zu non-finite positions\n", ms,
              threads, stats.skipped_faces, stats.nonfinite_positions);
}

}  // namespace

constexpr const char* kUsage =
    "usage: wrinkles example [--bend DEGREES] [--smoothing angle|uniform|none|vertex-index]\n"
    "                        [--rings N] [--segments N] [--threads N] [--heatmap FILE.png]\n"
    "Bends a built-in sleeve (a tube with a UV seam) at the elbow and prints its dynamic\n"
    "wrinkle weights: s > 0 compress (inner elbow), s < 0 stretch (outer elbow).\n"
    "--heatmap writes the weights unrolled in UV space, red compress, blue stretch, one band per\n"
    "smoothing mode (angle, uniform, none, vertex-index); the UV seam runs down the middle.\n"
    "Defaults: --bend 90 --smoothing angle --rings 64 --segments 48 --threads 2\n";
const CommandSpec& example_command() {
  static const CommandSpec spec{
      "example", "dynamic wrinkle weights of a built-in bent tube (a sleeve at the elbow)",
      kUsage,    {"--heatmap", "--bend", "--smoothing", "--rings", "--segments", "--threads"},
      {},        false};
  return spec;
}

int example(int argc, char** argv) {
  double bend = 90.0, threads = 2.0, rings = 64.0, segments = 48.0;
  std::string heatmap;
  Smoothing smoothing = Smoothing::angle;
  CommandLine cl(example_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [option, text] : cl.options()) {
    const char* a = option.c_str();
    const char* value = text.c_str();
    if (!std::strcmp(a, "--heatmap")) {
      heatmap = value;
      if (!output_named_as(heatmap, ".png")) {
        std::fprintf(stderr,
                     "wrinkles example: --heatmap %s: the heat map is a PNG (the name must end in .png)\n",
                     value);
        return 2;
      }
    } else if (!std::strcmp(a, "--bend")) {
      if (!parse_number(value, -170.0, 170.0, bend)) {
        std::fprintf(
            stderr, "wrinkles example: --bend must be a number of degrees in [-170, 170], got '%s'\n", value);
        return 2;
      }
    } else if (!std::strcmp(a, "--smoothing")) {
      if (!parse_name(value, smoothing)) {
        std::fprintf(stderr, "wrinkles example: --smoothing must be %s, got '%s'\n",
                     name_list<Smoothing>(" or ").c_str(), value);
        return 2;
      }
    } else if (!std::strcmp(a, "--rings") || !std::strcmp(a, "--segments") || !std::strcmp(a, "--threads")) {
      double& target = a[2] == 'r' ? rings : a[2] == 's' ? segments : threads;
      const double lo = a[2] == 'r'   ? 2
                        : a[2] == 's' ? 3
                                      : 1,
                   hi = a[2] == 't' ? 256 : 4096;  // threads: as every command
      if (!parse_number(value, lo, hi, target) || target != std::floor(target)) {
        std::fprintf(stderr, "wrinkles example: %s must be a whole number in [%g, %g], got '%s'\n", a, lo, hi,
                     value);
        return 2;
      }
    } else {
      std::fprintf(stderr, "wrinkles example: unknown option '%s' (try --help)\n", a);
      return 2;
    }
  }

  const TubeMesh tube = make_tube({.rings = uint32_t(rings), .segments = uint32_t(segments)});
  Topology topology;
  const Status status = build_topology(topology, tube.indices, tube.positions.data(), tube.vertex_count(), 0,
                                       {.smoothing = smoothing});
  if (!status) {
    std::fprintf(stderr, "wrinkles example: %s\n", status.message.c_str());
    return 1;
  }
  std::vector<float> deformed(tube.positions.size()), weights(tube.vertex_count());
  bend_tube(deformed.data(), tube, float(bend));
  ThreadPool pool{unsigned(threads)};
  WeightScratch scratch(topology, pool.size());
  const auto t0 = std::chrono::steady_clock::now();
  const FrameStats stats = compute_weights(weights, {}, topology, deformed.data(), 0, {}, scratch, &pool);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  print_summary(tube, topology, weights, stats, smoothing, bend, ms, pool.size());
  if (!heatmap.empty()) {
    const std::string error = write_heatmap(heatmap, tube, deformed, 768, 160, pool.size());
    if (!error.empty()) {
      std::fprintf(stderr, "wrinkles example: %s\n", error.c_str());
      return 1;
    }
    std::printf(
        "wrinkles example: wrote %s (the heat map; bands: angle, uniform, none, vertex-index; seam in the middle)\n",
        heatmap.c_str());
  }
  return 0;
}

}  // namespace wr::tools
