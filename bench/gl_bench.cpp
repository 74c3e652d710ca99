// wrinkles_gl_bench: per-frame GPU time of each stage (GL_TIME_ELAPSED queries), on whatever the
// headless context gives: llvmpipe here and in CI, a real GPU where one is present (the context's
// GL_RENDERER is printed as the `renderer` context field; say which card with any figure).
//
// Cases (manual time = the GPU time of the stage):
//   gl_weights/<path>/<tris>      deformation + the path's weight passes (geometry, compute, texture)
//   gl_shade/<base|wrinkles>/<tris>  the shading pass at 1280x720 over a cloth that fills the frame,
//                                 with the base normal map alone, or with animated (masked) +
//                                 dynamic wrinkles (`wrinkles`: the left half; `wrinkles_everywhere`:
//                                 a mask of 1 over the whole frame); the wrinkle cases also
//                                 times the base case in the same loop and reports
//                                 ratio_to_base = wrinkles / base (the target: <= 1.5 on
//                                 llvmpipe).
//   gl_compact_vs_exact/<tris>    the compute path's weight passes in the exact and the compact
//                                 precision, alternating frame by frame: exact_ms, compact_ms,
//                                 speedup_vs_exact
//   vk_vs_gl_compute/<tris>       one frame of the compute pipeline on Vulkan (wrinkles::vk: the
//                                 bent positions uploaded, then the face pass and the gather; and
//                                 again deformed on the GPU by the morph target) and on the GL
//                                 (update_weights on the compute path: deformation by the morph
//                                 target, then the same passes), wall-clock to completion, in the same
//                                 loop; reports vk_ms, vk_deform_ms, gl_ms, ratio_vk_to_gl and
//                                 ratio_vk_deform_to_gl. Here Vulkan is
//                                 lavapipe and the GL llvmpipe (both on the CPU: only the ratio means
//                                 anything).
// The weight cases' mesh is the procedural sleeve (a tube with a UV seam), bent 100 degrees through
// one morph target (rest + delta = the bent pose), so the weights are real and every path does its
// full work.
#include <epoxy/gl.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "character_gpu.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/procedural.h"
#ifdef WRINKLES_BENCH_HAVE_VULKAN
#include <chrono>

#include "wrinkles/vk/compute.h"
#endif

namespace {

using namespace wr;

struct Scene {
  std::unique_ptr<gl::Context> context;
  gl::Renderer renderer;
  TubeMesh tube;
  Topology topology;
  gl::GpuMesh mesh;
  gl::Texture base, maps, mask, full_mask;  // maps: stretch, compress (an array texture)
  gl::RenderTarget target;
  size_t triangles = 0;
};

io::Image pattern(uint32_t n, uint32_t channels, float (*f)(float u, float v, int c)) {
  io::Image img;
  img.width = img.height = n;
  img.channels = channels;
  img.bits = 8;
  img.pixels.resize(size_t(n) * n * channels);
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x)
      for (uint32_t c = 0; c < channels; ++c)
        img.pixels[(size_t(y) * n + x) * channels + c] = uint8_t(
            std::lround(std::clamp(f(float(x) / float(n), float(y) / float(n), int(c)), 0.0f, 1.0f) * 255));
  return img;
}

// The benchmark's own set-up must not fail: stop with the message if it does.
void check(const Status& status) {
  if (status) return;
  std::fprintf(stderr, "wrinkles_gl_bench: %s\n", status.message.c_str());
  std::exit(1);
}

Scene* scene_for(size_t triangles) {
  static std::unique_ptr<Scene> s;
  if (s && s->triangles == triangles) return s.get();
  if (!s) {
    s = std::make_unique<Scene>();
    Status error;
    s->context = gl::Context::create_headless(error, {.debug = false});
    if (!s->context || !(error = s->renderer.init())) {
      std::fprintf(stderr, "wrinkles_gl_bench: %s\n", error.message.c_str());
      std::exit(1);
    }
    s->renderer.set_timing(true);
    const io::Image base = pattern(1024, 3, [](float u, float v, int c) {
      return c == 2 ? 1.0f : 0.5f + 0.06f * std::sin(400 * (c ? v : u));
    });
    check(s->base.upload_normal_map(base.view()));
    const io::Image stretch = pattern(1024, 3, [](float u, float, int c) {
      return c == 0 ? 0.5f + 0.3f * std::sin(150 * u) : c == 1 ? 0.5f : 0.95f;
    });
    const io::Image compress = pattern(1024, 3, [](float, float v, int c) {
      return c == 1 ? 0.5f + 0.4f * std::sin(80 * v) : c == 0 ? 0.5f : 0.9f;
    });
    const ImageView stretch_view = stretch.view(), compress_view = compress.view();
    const ImageView* maps[] = {&stretch_view, &compress_view};
    check(s->maps.upload_normal_maps(maps));
    const io::Image mask =
        pattern(256, 4, [](float u, float, int c) { return c == 0 ? (u < 0.5f ? 1.0f : 0.0f) : 0.0f; });
    const io::Image full_mask = pattern(16, 4, [](float, float, int c) { return c == 0 ? 1.0f : 0.0f; });
    const ImageView mask_view = mask.view(), full_mask_view = full_mask.view();
    const ImageView* one[] = {&mask_view};
    check(s->mask.upload_masks(one));
    one[0] = &full_mask_view;
    check(s->full_mask.upload_masks(one));
    check(s->target.create(1280, 720, 1));
  }
  s->triangles = triangles;
  const uint32_t segments = 64, rings = uint32_t(triangles / (2 * segments)) + 1;
  s->tube = make_tube({.rings = rings, .segments = segments, .radius = 0.12f, .length = 1.0f});
  check(build_topology(s->topology, s->tube.indices, s->tube.positions.data(), s->tube.vertex_count(), 0));
  gl::MeshData m;
  const size_t V = s->tube.vertex_count();
  m.rest = s->tube.positions;
  m.uv = s->tube.uvs;
  m.normals.resize(3 * V);
  for (size_t v = 0; v < V; ++v) {
    const float x = m.rest[3 * v], z = m.rest[3 * v + 2], l = std::sqrt(x * x + z * z);
    m.normals[3 * v] = x / l;
    m.normals[3 * v + 1] = 0;
    m.normals[3 * v + 2] = z / l;
  }
  m.tangents.assign(4 * V, 0.0f);
  m.bias.assign(V, 0.0f);
  m.joints.assign(8 * V, 0);
  m.joint_weights.assign(8 * V, 0.0f);
  m.influences.assign(V, 0);
  std::vector<float> bent(3 * V);
  bend_tube(bent.data(), s->tube, 100);
  m.morph_count = 1;
  m.morph_deltas.resize(3 * V);
  for (size_t i = 0; i < 3 * V; ++i) m.morph_deltas[i] = bent[i] - m.rest[i];
  m.indices = s->tube.indices;
  if (Status e = s->mesh.upload(m, s->topology); !e) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    std::exit(1);
  }
  const float one = 1.0f;
  s->mesh.set_pose({}, {&one, 1});
  return s.get();
}

// The shading cases' mesh: a unit cloth in the XY plane facing the camera and filling the frame
// (so the pass is fragment-bound, the part wrinkles change), its left half squeezed to 0.7 of its
// width by a morph target (compress on the left, stretch nowhere), UV = position.
struct Cloth {
  Topology topology;
  gl::GpuMesh mesh;
};

Cloth* cloth_for(size_t triangles) {
  static std::unique_ptr<Cloth> c;
  if (c) return c.get();
  c = std::make_unique<Cloth>();
  const uint32_t n = uint32_t(std::sqrt(double(triangles) / 2)) + 1;  // n x n vertices
  gl::MeshData m;
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const float u = float(x) / float(n - 1), v = float(y) / float(n - 1);
      m.rest.insert(m.rest.end(), {u - 0.5f, v - 0.5f, 0.0f});
      m.uv.insert(m.uv.end(), {u, 1.0f - v});
      m.normals.insert(m.normals.end(), {0.0f, 0.0f, 1.0f});
      m.tangents.insert(m.tangents.end(), {1.0f, 0.0f, 0.0f, 1.0f});
      m.morph_deltas.insert(m.morph_deltas.end(), {u < 0.5f ? -0.3f * (0.5f - u) : -0.15f, 0.0f, 0.0f});
    }
  for (uint32_t y = 0; y + 1 < n; ++y)
    for (uint32_t x = 0; x + 1 < n; ++x) {
      const uint32_t a = y * n + x, b = a + 1, d = a + n, e = d + 1;
      m.indices.insert(m.indices.end(), {a, b, e, a, e, d});
    }
  const size_t V = size_t(n) * n;
  m.bias.assign(V, 0.0f);
  m.joints.assign(8 * V, 0);
  m.joint_weights.assign(8 * V, 0.0f);
  m.influences.assign(V, 0);
  m.morph_count = 1;
  check(build_topology(c->topology, m.indices, m.rest.data(), V, 0));
  if (Status e = c->mesh.upload(m, c->topology); !e) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    std::exit(1);
  }
  const float one = 1.0f;
  c->mesh.set_pose({}, {&one, 1});
  return c.get();
}

gl::DrawDesc camera() {
  gl::DrawDesc d;
  // 1280 x 720 looking straight at the cloth; a 0.42 x 0.42 window of it fills the frame.
  d.camera.eye[0] = -0.1f;
  d.camera.eye[1] = 0;
  d.camera.eye[2] = 0.8f;
  d.camera.target[0] = -0.1f;
  d.camera.target[1] = 0;
  d.camera.target[2] = 0;
  d.camera.fov_y_degrees = 30;
  d.light_direction[2] = 1.0f;
  return d;
}

void BM_gl_weights(benchmark::State& state, gl::WeightPath path) {
  Scene* s = scene_for(size_t(state.range(0)));
  state.counters["vertices"] = double(s->mesh.vertex_count());
  double deform = 0, weights = 0;
  for (auto _ : state) {
    check(s->renderer.update_weights(s->mesh, {.path = path}));
    const gl::Timings& t = s->renderer.timings();
    state.SetIterationTime((t.deform_ms + t.weights_ms) * 1e-3);
    deform += t.deform_ms;
    weights += t.weights_ms;
  }
  state.counters["deform_ms"] = deform / double(state.iterations());
  state.counters["weights_ms"] = weights / double(state.iterations());
  state.SetLabel(s->context->renderer() + ", " + s->renderer.timing_method());
}

// The compute path's talk's frame in both precisions, alternating frame by frame on the same mesh:
// weights_ms of each (the face pass and the gather; the deformation is the same for both) and
// speedup_vs_exact = exact / compact.
void BM_gl_compact_vs_exact(benchmark::State& state) {
  Scene* s = scene_for(size_t(state.range(0)));
  double exact = 0, compact = 0;
  for (auto _ : state) {
    check(s->renderer.update_weights(s->mesh, {.path = gl::WeightPath::compute}));
    const double e = s->renderer.timings().weights_ms;
    check(s->renderer.update_weights(s->mesh,
                                     {.path = gl::WeightPath::compute, .precision = Precision::compact}));
    const double c = s->renderer.timings().weights_ms;
    state.SetIterationTime(c * 1e-3);
    exact += e;
    compact += c;
  }
  state.counters["exact_ms"] = exact / double(state.iterations());
  state.counters["compact_ms"] = compact / double(state.iterations());
  state.counters["speedup_vs_exact"] = exact / compact;
  state.SetLabel(s->context->renderer() + ", " + s->renderer.timing_method());
}

void BM_gl_shade(benchmark::State& state, int wrinkles) {  // 0 base, 1 left half, 2 everywhere
  Scene* s = scene_for(100000);                            // the context, textures and target
  gl::GpuMesh& mesh = cloth_for(size_t(state.range(0)))->mesh;
  check(s->renderer.update_weights(mesh, {.path = gl::WeightPath::compute}));
  gl::Material with;
  with.base = &s->base;
  with.maps = &s->maps;
  with.masks = wrinkles == 2 ? &s->full_mask : &s->mask;
  with.mask_count = 1;
  with.set_signed_weight(0, 0.8f);
  gl::Material base_only = with;
  base_only.animated = base_only.dynamic = false;
  const gl::DrawDesc desc = camera();
  double base_ms = 0, wrinkle_ms = 0;
  for (auto _ : state) {
    s->renderer.draw(mesh, base_only, desc, s->target);
    const double b = s->renderer.timings().shading_ms;
    double w = b;
    if (wrinkles) {
      s->renderer.draw(mesh, with, desc, s->target);
      w = s->renderer.timings().shading_ms;
    }
    base_ms += b;
    wrinkle_ms += w;
    state.SetIterationTime(w * 1e-3);
  }
  if (wrinkles) state.counters["ratio_to_base"] = wrinkle_ms / base_ms;
  // How much of the frame the sleeve covers (the share of pixels that are not the clear colour).
  std::vector<uint8_t> rgba;
  s->target.read_rgba8(rgba);
  size_t covered = 0;
  for (size_t i = 0; i < rgba.size(); i += 4)
    covered += rgba[i] != rgba[0] || rgba[i + 1] != rgba[1] || rgba[i + 2] != rgba[2];
  state.counters["coverage"] = double(covered) / double(rgba.size() / 4);
  state.counters["base_ms"] = base_ms / double(state.iterations());
  state.SetLabel(s->context->renderer() + ", " + s->renderer.timing_method());
}

#ifdef WRINKLES_BENCH_HAVE_VULKAN
void BM_vk_vs_gl_compute(benchmark::State& state) {
  Scene* s = scene_for(size_t(state.range(0)));
  Status error;
  static std::unique_ptr<vk::Context> vulkan = vk::Context::create(error);
  if (!vulkan) return state.SkipWithError(("no Vulkan device: " + error.message).c_str());
  vk::ComputeMesh mesh(*vulkan), deforming(*vulkan);
  check(mesh.upload(s->topology, {}));
  std::vector<float> bent(3 * s->tube.vertex_count());
  bend_tube(bent.data(), s->tube, 100);
  // The same bend as the GL's morph target, deformed on the GPU (deform.comp).
  std::vector<float> delta(bent.size());
  for (size_t i = 0; i < bent.size(); ++i) delta[i] = bent[i] - s->tube.positions[i];
  check(deforming.upload(s->topology, {}));
  vk::DeformSource source;
  source.rest = s->tube.positions;
  source.morph_count = 1;
  source.morph_deltas = delta;
  check(deforming.upload_deformation(source));
  const float one = 1.0f;
  vk::Pose pose;
  pose.morph_weights = std::span<const float>(&one, 1);
  using clock = std::chrono::steady_clock;
  double vk_ms = 0, vk_deform_ms = 0, gl_ms = 0;
  for (auto _ : state) {
    const auto t0 = clock::now();
    check(mesh.update(bent.data(), 0, {}));
    const auto t1 = clock::now();
    check(s->renderer.update_weights(s->mesh, {.path = gl::WeightPath::compute}));
    glFinish();
    const auto t2 = clock::now();
    check(deforming.update(pose, {}));
    const auto t3 = clock::now();
    auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    vk_ms += ms(t0, t1);
    gl_ms += ms(t1, t2);
    vk_deform_ms += ms(t2, t3);
    state.SetIterationTime(ms(t0, t1) * 1e-3);
  }
  state.counters["vk_ms"] = vk_ms / double(state.iterations());
  state.counters["vk_deform_ms"] = vk_deform_ms / double(state.iterations());
  state.counters["gl_ms"] = gl_ms / double(state.iterations());
  state.counters["ratio_vk_to_gl"] = vk_ms / gl_ms;
  state.counters["ratio_vk_deform_to_gl"] = vk_deform_ms / gl_ms;
  state.counters["vertices"] = double(s->mesh.vertex_count());
  state.SetLabel(vulkan->device_name() + " vs " + s->context->renderer());
}
BENCHMARK(BM_vk_vs_gl_compute)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_CAPTURE(BM_gl_weights, geometry, gl::WeightPath::geometry)
    ->Arg(100000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gl_weights, compute, gl::WeightPath::compute)
    ->Arg(100000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_gl_compact_vs_exact)
    ->Name("gl_compact_vs_exact")
    ->Arg(100000)
    ->Arg(1000000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gl_weights, texture, gl::WeightPath::texture)
    ->Arg(100000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gl_shade, base, 0)->Arg(100000)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gl_shade, wrinkles, 1)->Arg(100000)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gl_shade, wrinkles_everywhere, 2)
    ->Arg(100000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
