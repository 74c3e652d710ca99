// Beyond the talk on the CPU (src/core/strain.cpp): the edge and directional measures, iterations,
// the response power and temporal smoothing. Expected values are derived on paper in each test's
// comment.
#include "wrinkles/strain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "kernels.h"  // detail::use_simd_kernels
#include "test_mesh.h"
#include "wrinkles/procedural.h"

namespace wr {
namespace {

// A flat grid of n x n quads in the XY plane, unit spacing, with uv = (x / n, y / n): u runs along
// +X, v along +Y.
struct Grid {
  std::vector<float> positions, uvs;
  std::vector<uint32_t> indices;
};
Grid make_grid(uint32_t n) {
  Grid g;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      g.positions.insert(g.positions.end(), {float(x), float(y), 0.0f});
      g.uvs.insert(g.uvs.end(), {float(x) / float(n), float(y) / float(n)});
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      g.indices.insert(g.indices.end(), {a, b, d, a, d, c});
    }
  return g;
}

std::vector<float> strain(const Topology& t, const StrainTopology& s, const std::vector<float>& deformed,
                          const StrainOptions& o, const WeightParams& params = {}, unsigned threads = 1,
                          TemporalState* temporal = nullptr, float dt = 0) {
  std::vector<float> out(t.vertex_count() * s.channels(), -7.0f);
  ThreadPool pool(threads);
  StrainScratch scratch(t, s, pool.size());
  compute_strain(out, t, s, deformed.data(), 0, params, o, scratch, temporal, dt, &pool);
  return out;
}

StrainTopology strain_topology(const Topology& t, const std::vector<float>& rest, Measure m,
                               const float* uvs = nullptr) {
  StrainTopology s;
  const Status status = build_strain(s, t, rest.data(), 0, uvs, m);
  EXPECT_TRUE(status) << status.message;
  return s;
}

// A closed-enough surface: every vertex of a tube (its ends included) scaled by k about the origin.
// Every edge length is multiplied by k, so (l - kl) / l = 1 - k for each edge and their mean;
// every area by k^2, so the area measure gives 1 - k^2.
TEST(Strain, UniformScaleGivesOneMinusKForEdgeAndOneMinusKSquaredForArea) {
  const TubeMesh tube = make_tube({.rings = 12, .segments = 10});
  const Topology t = test::build(tube.indices, tube.positions);
  for (const float k : {0.8f, 1.25f}) {
    const std::vector<float> d = test::scaled(tube.positions, k);
    for (float w :
         strain(t, strain_topology(t, tube.positions, Measure::edge), d, {.measure = Measure::edge}))
      ASSERT_NEAR(w, 1.0f - k, 1e-5f);
    for (float w : strain(t, strain_topology(t, tube.positions, Measure::area), d,
                          {.measure = Measure::area, .iterations = 1}))
      ASSERT_NEAR(w, std::clamp(1.0f - k * k, -1.0f, 1.0f), 1e-5f);
  }
}

// The rest pose is exactly 0 for every measure, as the area measure's shared formula makes it: the
// edge measure's rest lengths are the frame's own float formula (once 1 - l'/l with l in double gave
// -3.8e-8 on Blender's sleeve). A tube at odd, non-integer coordinates.
TEST(Strain, TheRestPoseGivesExactlyZeroForEveryMeasure) {
  TubeMesh tube = make_tube({.rings = 12, .segments = 10});
  for (size_t i = 0; i < tube.positions.size(); ++i)
    tube.positions[i] = 0.731f * tube.positions[i] + 0.1373f * float(i % 3) + 3.3f;
  const Topology t = test::build(tube.indices, tube.positions);
  for (Measure m : {Measure::area, Measure::edge})
    for (float w : strain(t, strain_topology(t, tube.positions, m), tube.positions, {.measure = m}))
      ASSERT_EQ(w, 0.0f) << int(m);
}

// The grid stretched along X (its u axis) by 1.25: every face's T = dP/du grows by 1.25 and B does
// not change, so s_u = 1 - 1.25 = -0.25 and s_v = 0 everywhere; along Y only s_v moves.
TEST(Strain, AStretchAlongUMovesOnlySu) {
  const Grid g = make_grid(6);
  const Topology t = test::build(g.indices, g.positions);
  const StrainTopology s = strain_topology(t, g.positions, Measure::directional, g.uvs.data());
  ASSERT_EQ(s.channels(), 2u);
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<float> d = g.positions;
    for (size_t v = 0; v < d.size() / 3; ++v) d[3 * v + size_t(axis)] *= 1.25f;
    const std::vector<float> w = strain(t, s, d, {.measure = Measure::directional});
    for (size_t v = 0; v < t.vertex_count(); ++v) {
      ASSERT_NEAR(w[2 * v + size_t(axis)], -0.25f, 1e-6f) << v;
      ASSERT_NEAR(w[2 * v + size_t(1 - axis)], 0.0f, 1e-6f) << v;
    }
  }
}

// A face with zero UV area contributes nothing: with every UV at one point no face contributes and
// every weight is 0 (the bias alone). A mesh without TEXCOORD_0 asked for `directional` is an error.
TEST(Strain, ZeroUvAreaContributesNothingAndNoUvsIsAnError) {
  const Grid g = make_grid(3);
  const Topology t = test::build(g.indices, g.positions);
  const std::vector<float> flat_uv(g.uvs.size(), 0.5f);
  const StrainTopology s = strain_topology(t, g.positions, Measure::directional, flat_uv.data());
  std::vector<float> d = test::scaled(g.positions, 1.5f);
  for (float w : strain(t, s, d, {.measure = Measure::directional})) ASSERT_EQ(w, 0.0f);
  StrainTopology none;
  const Status error = build_strain(none, t, g.positions.data(), 0, nullptr, Measure::directional);
  EXPECT_EQ(error.code, Result::invalid_argument);
  EXPECT_EQ(error.message, "the directional measure needs TEXCOORD_0");
}

// Iterations average averages: a uniform field (uniform scale) stays as it is, for any N.
TEST(Strain, IterationsLeaveAUniformFieldUnchanged) {
  const TubeMesh tube = make_tube({.rings = 10, .segments = 8});
  const Topology t = test::build(tube.indices, tube.positions);
  const std::vector<float> d = test::scaled(tube.positions, 0.9f);
  for (const Measure m : {Measure::area, Measure::edge})
    for (const uint32_t n : {1u, 4u, 32u}) {
      const float want = m == Measure::area ? 1.0f - 0.81f : 0.1f;
      for (float w : strain(t, strain_topology(t, tube.positions, m), d, {.measure = m, .iterations = n}))
        ASSERT_NEAR(w, want, 1e-5f);
    }
}

// On a grid with one squeezed corner the iterations are a diffusion: the spread (max - min) never
// grows from one N to the next, and after many the field is nearly flat.
TEST(Strain, IterationsConvergeOnAGrid) {
  const Grid g = make_grid(6);
  const Topology t = test::build(g.indices, g.positions);
  std::vector<float> d = g.positions;
  for (size_t v = 0; v < d.size() / 3; ++v)
    if (d[3 * v] <= 2 && d[3 * v + 1] <= 2) d[3 * v] *= 0.7f, d[3 * v + 1] *= 0.7f;  // a squeezed corner
  const StrainTopology s = strain_topology(t, g.positions, Measure::area);
  float previous = 1e9f;
  for (const uint32_t n : {0u, 1u, 2u, 4u, 16u, 64u, 256u}) {
    const std::vector<float> w = strain(t, s, d, {.measure = Measure::area, .iterations = n});
    const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
    const float spread = *hi - *lo;
    EXPECT_LE(spread, previous + 1e-6f) << n;
    if (n == 0) {
      EXPECT_GT(spread, 0.3f);
    }
    if (n == 256) {
      EXPECT_LT(spread, 0.01f);
    }
    previous = spread;
  }
}

// The power after the gains: uniform scale 0.8 gives s = 1 - 0.64 = 0.36 (area); gamma 0.5 gives
// sqrt(0.36) = 0.6 and gamma 2 gives 0.1296; a stretch keeps its sign: scale 1.1 gives 1 - 1.21 =
// -0.21, gain_stretch 2 makes it -0.42 and gamma 0.5 -sqrt(0.42).
TEST(Strain, PowerShapesTheResponseAfterTheGains) {
  const TubeMesh tube = make_tube({.rings = 8, .segments = 8});
  const Topology t = test::build(tube.indices, tube.positions);
  const StrainTopology s = strain_topology(t, tube.positions, Measure::area);
  const std::vector<float> squeezed = test::scaled(tube.positions, 0.8f),
                           grown = test::scaled(tube.positions, 1.1f);
  for (float w : strain(t, s, squeezed, {.power = 0.5f})) ASSERT_NEAR(w, 0.6f, 1e-5f);
  for (float w : strain(t, s, squeezed, {.power = 2.0f})) ASSERT_NEAR(w, 0.1296f, 1e-5f);
  for (float w : strain(t, s, grown, {.power = 0.5f}, {.gain_stretch = 2.0f}))
    ASSERT_NEAR(w, -std::sqrt(0.42f), 1e-5f);
}

// A step input: the tube at rest (s = 0) on the first frame, then collapsed to a point (every
// deformed area 0, s = 1) from then on. With attack tau, y = 1 - exp(-t / tau) after t seconds of
// steps dt: (1 - a)^n = exp(-n dt / tau) whatever dt, so at t = tau it is 1 - 1/e. Back at rest, the
// release tau_r takes it down to exp(-1) of that after tau_r.
TEST(Strain, AStepWithAttackTauReachesOneMinusOneOverEAfterTauAtAnyStep) {
  const TubeMesh tube = make_tube({.rings = 6, .segments = 6});
  const Topology t = test::build(tube.indices, tube.positions);
  const StrainTopology s = strain_topology(t, tube.positions, Measure::area);
  const std::vector<float> point = test::scaled(tube.positions, 0.0f);
  const float tau = 0.5f, tau_release = 0.25f;
  const StrainOptions o{.attack = tau, .release = tau_release};
  for (const std::vector<float>& steps :
       {std::vector<float>(30, 1.0f / 60), std::vector<float>(12, 1.0f / 24),
        std::vector<float>{0.3f, 0.2f}}) {
    TemporalState state;
    std::vector<float> w = strain(t, s, tube.positions, o, {}, 1, &state, 0);  // the first frame: y = x = 0
    for (float x : w) ASSERT_EQ(x, 0.0f);
    for (float dt : steps) w = strain(t, s, point, o, {}, 1, &state, dt);
    for (float x : w) ASSERT_NEAR(x, 1.0f - std::exp(-1.0f), 1e-5f) << steps.size() << " steps";
    const float peak = w[0];
    for (int k = 0; k < 5; ++k) w = strain(t, s, tube.positions, o, {}, 1, &state, tau_release / 5);
    for (float x : w) ASSERT_NEAR(x, peak * std::exp(-1.0f), 1e-5f);
    state.reset();  // the next frame takes its input as it is
    w = strain(t, s, point, o, {}, 1, &state, 0.01f);
    for (float x : w) ASSERT_EQ(x, 1.0f);
  }
}

// Temporal smoothing, power and bias against their definition written out here, bit for bit, over
// frames of a bending tube with gains and a bias: the point weights are compute_weights' with
// default parameters (the area measure's point average), then per vertex y = gain * s, the power
// (copysign(|y|^g, y)), y = temporal_step(y_prev, y, dt, attack, release) after the first frame, and
// finish_weight(y, 1, 1, bias). Covers the library's one-loop response (no power) and its general
// one (power 0.7).
TEST(Strain, TemporalSmoothingIsTemporalStepBitForBit) {
  const TubeMesh tube = make_tube({.rings = 24, .segments = 16});
  const Topology t = test::build(tube.indices, tube.positions);
  const StrainTopology s = strain_topology(t, tube.positions, Measure::area);
  std::vector<float> bias(tube.vertex_count());
  for (size_t v = 0; v < bias.size(); ++v) bias[v] = 0.05f * std::sin(float(v));
  const WeightParams params{.gain_stretch = 1.5f, .gain_compress = 0.7f, .bias = bias.data()};
  for (const float power : {1.0f, 0.7f}) {
    const StrainOptions o{.power = power, .attack = 0.08f, .release = 0.25f};
    TemporalState state;
    std::vector<float> y(tube.vertex_count());
    for (int frame = 0; frame < 6; ++frame) {
      const float dt = frame == 0 ? 0.0f : 1.0f / 30 + 0.01f * float(frame);
      std::vector<float> bent(tube.positions.size());
      bend_tube(bent.data(), tube, float(frame % 3) * 40.0f);
      const std::vector<float> w = strain(t, s, bent, o, params, 2, &state, dt);
      const std::vector<float> point = test::weigh(t, bent, {}).vertex;
      for (size_t v = 0; v < w.size(); ++v) {
        float x = (point[v] < 0.0f ? params.gain_stretch : params.gain_compress) * point[v];
        if (power != 1.0f) x = std::copysign(std::pow(std::fabs(x), power), x);
        y[v] = frame == 0 ? x : temporal_step(y[v], x, dt, o.attack, o.release);
        const float expected = finish_weight(y[v], 1.0f, 1.0f, bias[v]);
        ASSERT_EQ(std::memcmp(&w[v], &expected, sizeof(float)), 0)
            << "power " << power << " frame " << frame << " vertex " << v << ": " << w[v] << " vs "
            << expected;
      }
    }
  }
}

// The area measure's temporal smoothing against the same definition written out here, bit for bit:
// with a strided bias (the general response), on 1, 2 and 3 threads and several blocks, over frames
// that include a non-finite position (a frame the weights redo, which must step from the previous
// state once) and the frame after it.
TEST(Strain, TemporalStepsOnceOnEveryFrameAndThreadCount) {
  const TubeMesh tube = make_tube({.rings = 30, .segments = 16});
  const Topology t = test::build(tube.indices, tube.positions, {.block_faces = 200});  // several blocks
  const StrainTopology s = strain_topology(t, tube.positions, Measure::area);
  std::vector<float> bias(2 * tube.vertex_count());  // every other float: a stride of 8 bytes
  for (size_t v = 0; v < bias.size(); ++v) bias[v] = 0.04f * std::cos(float(v));
  const WeightParams params{
      .gain_stretch = 1.4f, .gain_compress = 0.8f, .bias = bias.data(), .bias_stride = 8};
  const StrainOptions o{.attack = 0.05f, .release = 0.3f};
  for (const unsigned threads : {1u, 2u, 3u}) {
    TemporalState state;
    std::vector<float> y(tube.vertex_count());
    for (int frame = 0; frame < 5; ++frame) {
      const float dt = frame == 0 ? 0.0f : 1.0f / 40;
      std::vector<float> bent(tube.positions.size());
      bend_tube(bent.data(), tube, 25.0f * float(frame));
      if (frame == 2) bent[3 * 40 + 1] = std::numeric_limits<float>::quiet_NaN();
      const std::vector<float> w = strain(t, s, bent, o, params, threads, &state, dt);
      const std::vector<float> point = test::weigh(t, bent, {}).vertex;
      for (size_t v = 0; v < w.size(); ++v) {
        const float x = (point[v] < 0.0f ? params.gain_stretch : params.gain_compress) * point[v];
        y[v] = frame == 0 ? x : temporal_step(y[v], x, dt, o.attack, o.release);
        const float expected = finish_weight(y[v], 1.0f, 1.0f, bias[2 * v]);
        ASSERT_EQ(std::memcmp(&w[v], &expected, sizeof(float)), 0)
            << threads << " threads, frame " << frame << ", vertex " << v << ": " << w[v] << " vs "
            << expected;
      }
    }
  }
}

// Both taus 0: temporal smoothing is off, and the frame is compute_weights' exactly.
TEST(Strain, TemporalWithBothTausZeroIsNoSmoothingAndPlainIsComputeWeights) {
  const TubeMesh tube = make_tube({.rings = 16, .segments = 12});
  const Topology t = test::build(tube.indices, tube.positions);
  const StrainTopology s = strain_topology(t, tube.positions, Measure::area);
  std::vector<float> bent(tube.positions.size());
  bend_tube(bent.data(), tube, 80);
  const WeightParams params{.gain_stretch = 1.5f, .gain_compress = 0.7f};
  const std::vector<float> plain = test::weigh(t, bent, params).vertex;
  TemporalState state;
  for (int frame = 0; frame < 3; ++frame) {
    const std::vector<float> w = strain(t, s, frame == 1 ? tube.positions : bent, {.attack = 0, .release = 0},
                                        params, 1, &state, 0.1f);
    if (frame != 1) {
      EXPECT_EQ(std::memcmp(w.data(), plain.data(), w.size() * sizeof(float)), 0);
    }
  }
  // The option path itself (not compute_weights): a temporal frame that starts a history takes its
  // input as it is, and gain * s + bias then is the same float operations as compute_weights' finish,
  // so it gives the same bits. A frame without smoothing in between ends the history, so the frame
  // after it starts over too.
  TemporalState fresh;
  const StrainOptions smoothing{.attack = 0.2f, .release = 0.2f};
  std::vector<float> w = strain(t, s, bent, smoothing, params, 1, &fresh, 0.0f);
  EXPECT_EQ(std::memcmp(w.data(), plain.data(), plain.size() * sizeof(float)), 0);
  w = strain(t, s, tube.positions, smoothing, params, 1, &fresh,
             0.1f);  // smoothed towards rest: not plain's rest
  EXPECT_NE(
      std::memcmp(w.data(), test::weigh(t, tube.positions, params).vertex.data(), w.size() * sizeof(float)),
      0);
  strain(t, s, tube.positions, {}, params, 1, &fresh, 0.1f);  // no smoothing: the history ends
  w = strain(t, s, bent, smoothing, params, 1, &fresh, 0.1f);
  EXPECT_EQ(std::memcmp(w.data(), plain.data(), plain.size() * sizeof(float)), 0);
}

// A fan where a plain mean and an angle-weighted mean differ, so each option is told apart from its
// look-alikes. Centre c = (0, 0), p1 = (1, 0), p2 = (1/2, sqrt(3)/2), p3 = (-1, 0); f0 = (c, p1, p2)
// is equilateral (60 degrees at every corner), f1 = (c, p2, p3) has 120 degrees at c and 30 at p2
// and p3. UVs are the positions' x, y. The frame moves p1 to (1/2, 0), halving f0: s_f0 = 1/2,
// s_f1 = 0. Worked out on paper:
// - area, angle: s_c = (60 * 1/2 + 120 * 0) / 180 = 1/6 (a plain mean would give 1/4), s_p1 = 1/2,
//   s_p2 = (60 * 1/2 + 30 * 0) / 90 = 1/3, s_p3 = 0.
// - edge: at c the edges to p1 (1 -> 1/2: 1/2), p2 and p3 (unchanged: 0), mean 1/6; at p1 the edges
//   to c (1/2) and p2 (1 -> sqrt(3)/2: 1 - sqrt(3)/2), mean (3/2 - sqrt(3)/2) / 2.
// - one iteration: t_f0 = (1/6 + 1/2 + 1/3) / 3 = 1/3, t_f1 = (1/6 + 1/3 + 0) / 3 = 1/6, so
//   s_c = (60 * 1/3 + 120 * 1/6) / 180 = 2/9 (a plain mean: 1/4).
// - directional: in f0, e1 = (1/2, 0), e2 = (1/2, sqrt(3)/2) against du, dv = (1, 0), (1/2,
//   sqrt(3)/2): det = sqrt(3)/2, T' = e1 (|T'| = 1/2, s_u = 1/2), B' = -(1/sqrt(3)) e1 + (2/sqrt(3))
//   e2 = (1/(2 sqrt(3)), 1), |B'| = sqrt(13/12), s_v = 1 - sqrt(13/12). At c: s_u = 1/6 and
//   s_v = (1 - sqrt(13/12)) / 3.
// - power 1/2 after a compress gain of 2: at c sqrt(2/6).
// - temporal, attack 0.1 s and release 0.4 s: the rest frame (y = 0), then the fan (dt 0.05: y = 1/6
//   (1 - e^-0.5) at c), then rest again (dt 0.1: y times e^-0.25).
TEST(Strain, EachOptionOnAFanWhereAnglesAndPlainMeansDiffer) {
  const float h = std::sqrt(3.0f) / 2;
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0.5f, h, 0, -1, 0, 0};
  const std::vector<float> uvs = {0, 0, 1, 0, 0.5f, h, -1, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
  std::vector<float> moved = rest;
  moved[3] = 0.5f;
  const Topology t = test::build(indices, rest);
  const double third = 1.0 / 3, sixth = 1.0 / 6;
  const StrainTopology area = strain_topology(t, rest, Measure::area);
  const std::vector<float> a = strain(t, area, moved, {});
  const double want_area[4] = {sixth, 0.5, third, 0.0};
  for (size_t v = 0; v < 4; ++v) EXPECT_NEAR(a[v], want_area[v], 1e-6) << "area, vertex " << v;
  const std::vector<float> e =
      strain(t, strain_topology(t, rest, Measure::edge), moved, {.measure = Measure::edge});
  EXPECT_NEAR(e[0], sixth, 1e-6);
  EXPECT_NEAR(e[1], (1.5 - std::sqrt(3.0) / 2) / 2, 1e-6);
  const std::vector<float> i = strain(t, area, moved, {.iterations = 1});
  EXPECT_NEAR(i[0], 2.0 / 9, 1e-6);
  const std::vector<float> d = strain(t, strain_topology(t, rest, Measure::directional, uvs.data()), moved,
                                      {.measure = Measure::directional});
  EXPECT_NEAR(d[0], sixth, 1e-6);
  EXPECT_NEAR(d[1], (1 - std::sqrt(13.0 / 12)) / 3, 1e-6);
  EXPECT_NEAR(d[2], 0.5, 1e-6);  // p1: f0 alone
  EXPECT_NEAR(d[3], 1 - std::sqrt(13.0 / 12), 1e-6);
  const std::vector<float> p = strain(t, area, moved, {.power = 0.5f}, {.gain_compress = 2.0f});
  EXPECT_NEAR(p[0], std::sqrt(2.0 / 6), 1e-6);
  TemporalState state;
  const StrainOptions smooth{.attack = 0.1f, .release = 0.4f};
  strain(t, area, rest, smooth, {}, 1, &state, 0.0f);
  const double y = sixth * (1 - std::exp(-0.5));
  EXPECT_NEAR(strain(t, area, moved, smooth, {}, 1, &state, 0.05f)[0], y, 1e-6);
  EXPECT_NEAR(strain(t, area, rest, smooth, {}, 1, &state, 0.1f)[0], y * std::exp(-0.25), 1e-6);
}

// Every new option gives the same bits on 1, 2 and 3 threads (a mesh large enough for several chunks).
TEST(Strain, ThreadCountsGiveIdenticalBitsForEveryOption) {
  const TubeMesh tube = make_tube({.rings = 220, .segments = 64});
  const Topology t = test::build(tube.indices, tube.positions);
  std::vector<float> bent(tube.positions.size());
  bend_tube(bent.data(), tube, 95);
  const StrainOptions cases[] = {
      {.measure = Measure::edge},
      {.measure = Measure::directional},
      {.measure = Measure::area, .iterations = 3},
      {.measure = Measure::edge, .iterations = 2, .power = 0.7f},
      {.measure = Measure::directional, .iterations = 1, .power = 1.5f, .attack = 0.1f, .release = 0.3f}};
  std::vector<float> bias(t.vertex_count());
  for (size_t v = 0; v < bias.size(); ++v) bias[v] = 0.1f * std::sin(float(v));
  for (const StrainOptions& o : cases) {
    const StrainTopology s = strain_topology(t, tube.positions, o.measure, tube.uvs.data());
    std::vector<float> one;
    for (const unsigned threads : {1u, 2u, 3u}) {
      TemporalState state;
      std::vector<float> w =
          strain(t, s, tube.positions, o, {.gain_compress = 1.3f, .bias = bias.data()}, threads, &state, 0);
      w = strain(t, s, bent, o, {.gain_compress = 1.3f, .bias = bias.data()}, threads, &state, 1.0f / 60);
      for (float x : w) ASSERT_TRUE(std::isfinite(x) && x >= -1 && x <= 1);
      if (threads == 1)
        one = w;
      else
        EXPECT_EQ(std::memcmp(w.data(), one.data(), w.size() * sizeof(float)), 0)
            << to_string(o.measure) << ", " << threads << " threads";
    }
    size_t moved = 0;
    for (float x : one) moved += std::fabs(x) > 0.05f;
    EXPECT_GT(moved, one.size() / 20) << to_string(o.measure) << ": the bend shows";
  }
}

// The meshes the plain-definition tests below run on: a bent tube in its generated order (with a
// face of zero area, {5, 5, 6}: its edge 5-5 has zero length), the same tube shuffled (the kernel's
// own face order), and the tube with 70000 unused vertices between its halves (wide blocks, and
// groups with no corners).
struct OracleCase {
  const char* name;
  std::vector<uint32_t> indices;
  std::vector<float> rest, deformed, uvs;
};

std::vector<OracleCase> oracle_cases() {
  auto bent = [](const char* name, const TubeMesh& tube) {
    OracleCase c{name, tube.indices, tube.positions, std::vector<float>(tube.positions.size()), tube.uvs};
    bend_tube(c.deformed.data(), tube, 80.0f);
    return c;
  };
  const TubeMesh ordered = make_tube({.rings = 40, .segments = 24});
  TubeMesh shuffled = ordered;
  shuffle_tube(shuffled, 9);
  std::vector<OracleCase> cases = {bent("ordered", ordered), bent("shuffled", shuffled)};
  cases[0].indices.insert(cases[0].indices.end(), {5, 5, 6});
  OracleCase padded = bent("padded", ordered);
  const uint32_t half = uint32_t(ordered.vertex_count() / 2), gap = 70000;
  padded.rest.insert(padded.rest.begin() + 3 * size_t(half), 3 * size_t(gap), 0.5f);
  padded.deformed.insert(padded.deformed.begin() + 3 * size_t(half), 3 * size_t(gap), 0.5f);
  padded.uvs.insert(padded.uvs.begin() + 2 * size_t(half), 2 * size_t(gap), 0.0f);
  for (uint32_t& v : padded.indices) v += v >= half ? gap : 0;
  cases.push_back(std::move(padded));
  return cases;
}

// The iterations run in the frame layout's blocks (each block's own groups by its ELL gather, the
// groups that straddle blocks from the faces handed to them, summed in corner order), and must give
// the bits of the definition done plainly: N times, per face t_f = (p(v0) + p(v1) + p(v2)) / 3, then
// per vertex the sum over its group's corners, in corner order, of corner weight x t_f (the corner
// weights sum to 1 per group, so nothing is divided). The plain loop below is that, from the
// measure's own output (iterations 0) and the Topology's public groups and weights; the response
// is the identity here (gains 1, no bias: finish_weight of a value in [-1, 1]). Cases: one block
// and many, the kernel's own face order (a shuffled tube), wide blocks and unused vertices (a
// padded tube), a degenerate face, every smoothing mode, the three measures (two channels for
// directional), 1 to 3 threads, and the portable kernels.
TEST(Strain, IterationsInBlocksGiveTheBitsOfThePlainDefinition) {
  for (const OracleCase& c : oracle_cases())
    for (Smoothing mode : {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index})
      for (uint32_t block_faces : {0u, 150u}) {
        const Topology t = test::build(c.indices, c.rest, {.smoothing = mode, .block_faces = block_faces});
        std::vector<uint32_t> offsets, corners;
        group_corners(t, offsets, corners);
        for (Measure m : {Measure::area, Measure::edge, Measure::directional}) {
          const StrainTopology s = strain_topology(t, c.rest, m, c.uvs.data());
          const size_t C = s.channels();
          std::vector<float> bias(2 * t.vertex_count());
          for (size_t v = 0; v < t.vertex_count(); ++v) bias[2 * v] = 0.3f * std::sin(float(v));
          // The plain definition, from the measure's point weights.
          std::vector<float> p = strain(t, s, c.deformed, {.measure = m});
          std::vector<float> face(t.face_count() * C);
          for (uint32_t n = 1; n <= 3; ++n) {
            for (size_t f = 0; f < t.face_count(); ++f)
              for (size_t k = 0; k < C; ++k)
                face[C * f + k] = (p[C * t.indices()[3 * f] + k] + p[C * t.indices()[3 * f + 1] + k] +
                                   p[C * t.indices()[3 * f + 2] + k]) /
                                  3.0f;
            for (size_t v = 0; v < t.vertex_count(); ++v) {
              const uint32_t g = t.vertex_groups()[v];
              for (size_t k = 0; k < C; ++k) {
                float sum = 0.0f;
                for (uint32_t e = offsets[g]; e < offsets[g + 1]; ++e)
                  sum += t.corner_weights()[corners[e]] * face[C * (corners[e] / 3) + k];
                p[C * v + k] = finish_weight(sum, 1.0f, 1.0f, 0.0f);
              }
            }
            for (unsigned threads : {1u, 2u, 3u}) {
              const std::vector<float> w =
                  strain(t, s, c.deformed, {.measure = m, .iterations = n}, {}, threads);
              ASSERT_EQ(std::memcmp(w.data(), p.data(), p.size() * sizeof(float)), 0)
                  << c.name << ", " << to_string(mode) << ", blocks of " << block_faces << ", "
                  << to_string(m) << ", " << n << " iterations, " << threads << " threads";
            }
            const bool previous = detail::use_simd_kernels(false);
            const std::vector<float> w = strain(t, s, c.deformed, {.measure = m, .iterations = n}, {}, 2);
            detail::use_simd_kernels(previous);
            ASSERT_EQ(std::memcmp(w.data(), p.data(), p.size() * sizeof(float)), 0)
                << c.name << ", " << to_string(mode) << ", " << to_string(m) << ", portable kernels";
            // Gains and a strided bias, applied as the last iteration writes: finish_weight of the
            // same values.
            const std::vector<float> g = strain(t, s, c.deformed, {.measure = m, .iterations = n},
                                                {.gain_stretch = 0.7f,
                                                 .gain_compress = 1.3f,
                                                 .bias = bias.data(),
                                                 .bias_stride = 2 * sizeof(float)},
                                                2);
            for (size_t i = 0; i < p.size(); ++i)
              ASSERT_EQ(g[i], finish_weight(p[i], 0.7f, 1.3f, bias[2 * (i / C)]))
                  << c.name << ", " << to_string(m) << ", gains and bias, value " << i;
          }
        }
      }
}

// The directional measure runs in the frame layout's blocks too, and must give the bits of its
// definition done plainly: per face, from the rest coefficients (face_uv(): T = a e1 + b e2,
// B = c e1 + d e2, 1 / |T|, 1 / |B|), s_u = clamp(1 - |T'| / |T|) and s_v likewise, or nothing
// where the face has no UV area or meets a non-finite position; per vertex, the sum over its
// group's contributing corners (corner order) of corner weight x s, divided by the sum of those
// weights. The plain loop below is that (clamp as comparisons, as written). The frame's counts must
// match too: faces that contribute nothing, and every non-finite position (used by a face or not).
// Cases as for the iterations, plus frames with a NaN and an infinite position.
TEST(Strain, DirectionalInBlocksGivesTheBitsOfThePlainDefinition) {
  std::vector<OracleCase> cases = oracle_cases();
  cases[0].uvs[2 * 30] = cases[0].uvs[2 * 31];  // faces with zero UV area
  cases[0].uvs[2 * 30 + 1] = cases[0].uvs[2 * 31 + 1];
  for (const OracleCase& c : cases)
    for (Smoothing mode : {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index})
      for (uint32_t block_faces : {0u, 150u}) {
        const Topology t = test::build(c.indices, c.rest, {.smoothing = mode, .block_faces = block_faces});
        const StrainTopology s = strain_topology(t, c.rest, Measure::directional, c.uvs.data());
        std::vector<uint32_t> offsets, corners;
        group_corners(t, offsets, corners);
        const size_t V = t.vertex_count(), F = t.face_count();
        // Frames: bent; a NaN on a used vertex; an infinity on the last vertex (used, or in the
        // padded case an unused one).
        std::vector<std::vector<float>> frames(3, c.deformed);
        frames[1][3 * t.indices()[7] + 1] = std::numeric_limits<float>::quiet_NaN();
        frames[2][3 * (V - 1) + 2] = std::numeric_limits<float>::infinity();
        if (std::string(c.name) == "padded")
          frames[2][3 * (V / 2) + 0] = -std::numeric_limits<float>::infinity();
        for (size_t k = 0; k < frames.size(); ++k) {
          const std::vector<float>& d = frames[k];
          std::vector<float> face(2 * F, 0.0f), expected(2 * V, 0.0f);
          std::vector<unsigned char> ok(F, 0);
          size_t skipped = 0, nonfinite = 0;
          for (size_t v = 0; v < V; ++v)
            nonfinite +=
                !(std::isfinite(d[3 * v]) && std::isfinite(d[3 * v + 1]) && std::isfinite(d[3 * v + 2]));
          auto clamp = [](float x) { return x < -1.0f ? -1.0f : x > 1.0f ? 1.0f : x; };
          for (size_t f = 0; f < F; ++f) {
            const float* uv = &s.face_uv()[6 * f];
            const float* p[3] = {&d[3 * t.indices()[3 * f]], &d[3 * t.indices()[3 * f + 1]],
                                 &d[3 * t.indices()[3 * f + 2]]};
            float T2 = 0, B2 = 0;
            for (int a = 0; a < 3; ++a) {
              const float e1 = p[1][a] - p[0][a], e2 = p[2][a] - p[0][a];
              const float tc = uv[0] * e1 + uv[1] * e2, bc = uv[2] * e1 + uv[3] * e2;
              T2 += tc * tc;
              B2 += bc * bc;
            }
            if (!(uv[4] > 0.0f) || !std::isfinite(T2) || !std::isfinite(B2)) {
              ++skipped;
              continue;
            }
            face[2 * f] = clamp(1.0f - std::sqrt(T2) * uv[4]);
            face[2 * f + 1] = clamp(1.0f - std::sqrt(B2) * uv[5]);
            ok[f] = 1;
          }
          for (size_t v = 0; v < V; ++v) {
            const uint32_t g = t.vertex_groups()[v];
            float su = 0, sv = 0, den = 0;
            for (uint32_t e = offsets[g]; e < offsets[g + 1]; ++e) {
              const uint32_t f = corners[e] / 3;
              if (!ok[f]) continue;
              const float w = t.corner_weights()[corners[e]];
              su += w * face[2 * f];
              sv += w * face[2 * f + 1];
              den += w;
            }
            expected[2 * v] = finish_weight(den > 0.0f ? su / den : 0.0f, 1.0f, 1.0f, 0.0f);
            expected[2 * v + 1] = finish_weight(den > 0.0f ? sv / den : 0.0f, 1.0f, 1.0f, 0.0f);
          }
          for (int simd = 1; simd >= 0; --simd)
            for (unsigned threads : {1u, 2u, 3u}) {
              const bool previous = detail::use_simd_kernels(simd != 0);
              std::vector<float> w(2 * V, -7.0f);
              ThreadPool pool(threads);
              StrainScratch scratch(t, s, pool.size());
              const FrameStats stats = compute_strain(
                  w, t, s, d.data(), 0, {}, {.measure = Measure::directional}, scratch, nullptr, 0, &pool);
              detail::use_simd_kernels(previous);
              const std::string where = std::string(c.name) + ", " + std::string(to_string(mode)) +
                                        ", blocks of " + std::to_string(block_faces) + ", frame " +
                                        std::to_string(k) + ", " + std::to_string(threads) + " threads" +
                                        (simd ? "" : ", portable");
              ASSERT_EQ(std::memcmp(w.data(), expected.data(), w.size() * sizeof(float)), 0) << where;
              EXPECT_EQ(stats.skipped_faces, skipped) << where;
              EXPECT_EQ(stats.nonfinite_positions, nonfinite) << where;
            }
          // Gains and a bias, applied as the measure's last pass writes: finish_weight of the same values.
          std::vector<float> bias(V), g(2 * V);
          for (size_t v = 0; v < V; ++v) bias[v] = 0.3f * std::sin(float(v));
          ThreadPool pool(2);
          StrainScratch scratch(t, s, pool.size());
          compute_strain(g, t, s, d.data(), 0,
                         {.gain_stretch = 0.7f, .gain_compress = 1.3f, .bias = bias.data()},
                         {.measure = Measure::directional}, scratch, nullptr, 0, &pool);
          for (size_t i = 0; i < g.size(); ++i)
            ASSERT_EQ(g[i], finish_weight(expected[i], 0.7f, 1.3f, bias[i / 2]))
                << c.name << ", gains and bias, " << i;
        }
      }
}

// The edge measure computes each welded edge once and averages per group through a table, and
// must give the bits of its definition done plainly: per group (edge_groups()), the plain mean over
// its neighbours (edge_others(), ascending) of clamp((l - l') / l), l' between the representatives'
// deformed positions, leaving out edges of zero rest length and those that meet a non-finite
// position; each vertex takes its group's mean. The counts must match: every non-finite position.
TEST(Strain, EdgeThroughItsTablesGivesTheBitsOfThePlainDefinition) {
  for (const OracleCase& c : oracle_cases())
    for (Smoothing mode : {Smoothing::angle, Smoothing::vertex_index}) {
      const Topology t = test::build(c.indices, c.rest, {.smoothing = mode, .block_faces = 150});
      const StrainTopology s = strain_topology(t, c.rest, Measure::edge);
      const size_t V = t.vertex_count();
      std::vector<std::vector<float>> frames(4, c.deformed);
      frames[1][3 * t.indices()[7] + 1] = std::numeric_limits<float>::quiet_NaN();
      frames[2][3 * (V - 1) + 2] = std::numeric_limits<float>::infinity();
      frames[3][3 * t.indices()[40]] = 3e38f;  // finite, but its edges' lengths overflow
      if (std::string(c.name) == "padded") frames[2][3 * (V / 2)] = -std::numeric_limits<float>::infinity();
      for (size_t k = 0; k < frames.size(); ++k) {
        const std::vector<float>& d = frames[k];
        const size_t G = s.edge_representatives().size();
        std::vector<float> mean(G), expected(V);
        size_t nonfinite = 0;
        for (size_t v = 0; v < V; ++v)
          nonfinite +=
              !(std::isfinite(d[3 * v]) && std::isfinite(d[3 * v + 1]) && std::isfinite(d[3 * v + 2]));
        auto clamp = [](float x) { return x < -1.0f ? -1.0f : x > 1.0f ? 1.0f : x; };
        for (size_t g = 0; g < G; ++g) {
          const float* p = &d[3 * size_t(s.edge_representatives()[g])];
          float sum = 0.0f;
          uint32_t n = 0;
          for (uint32_t e = s.edge_offsets()[g]; e < s.edge_offsets()[g + 1]; ++e) {
            const float l = s.edge_rest_lengths()[e];
            if (!(l > 0.0f)) continue;
            const float* q = &d[3 * size_t(s.edge_representatives()[s.edge_others()[e]])];
            const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            const float now = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (!std::isfinite(now)) continue;
            sum += clamp((l - now) / l);
            ++n;
          }
          mean[g] = n ? sum / float(n) : 0.0f;
        }
        for (size_t v = 0; v < V; ++v)
          expected[v] = finish_weight(mean[s.edge_groups()[v]], 1.0f, 1.0f, 0.0f);
        for (int simd = 1; simd >= 0; --simd)
          for (unsigned threads : {1u, 2u, 3u}) {
            const bool previous = detail::use_simd_kernels(simd != 0);
            std::vector<float> w(V, -7.0f);
            ThreadPool pool(threads);
            StrainScratch scratch(t, s, pool.size());
            const FrameStats stats = compute_strain(w, t, s, d.data(), 0, {}, {.measure = Measure::edge},
                                                    scratch, nullptr, 0, &pool);
            detail::use_simd_kernels(previous);
            const std::string where = std::string(c.name) + ", " + std::string(to_string(mode)) + ", frame " +
                                      std::to_string(k) + ", " + std::to_string(threads) + " threads" +
                                      (simd ? "" : ", portable");
            ASSERT_EQ(std::memcmp(w.data(), expected.data(), w.size() * sizeof(float)), 0) << where;
            EXPECT_EQ(stats.nonfinite_positions, nonfinite) << where;
          }
        // Gains and a bias, applied as the measure's last pass writes: finish_weight of the same values.
        std::vector<float> bias(V), g(V);
        for (size_t v = 0; v < V; ++v) bias[v] = 0.3f * std::sin(float(v));
        ThreadPool pool(2);
        StrainScratch scratch(t, s, pool.size());
        compute_strain(g, t, s, d.data(), 0,
                       {.gain_stretch = 0.7f, .gain_compress = 1.3f, .bias = bias.data()},
                       {.measure = Measure::edge}, scratch, nullptr, 0, &pool);
        for (size_t v = 0; v < V; ++v)
          ASSERT_EQ(g[v], finish_weight(expected[v], 0.7f, 1.3f, bias[v]))
              << c.name << ", gains and bias, " << v;
      }
    }
}

TEST(Strain, BadOptionsAreNamed) {
  EXPECT_EQ(validate(StrainOptions{.power = 0.0f}).message, "power must be > 0, got 0");
  EXPECT_EQ(validate(StrainOptions{.iterations = 257}).message, "iterations must be at most 256, got 257");
  EXPECT_EQ(validate(StrainOptions{.attack = -1.0f}).message, "temporal attack must be >= 0 seconds, got -1");
  EXPECT_EQ(validate(StrainOptions{.release = NAN}).code, Result::invalid_argument);
  EXPECT_TRUE(
      validate(StrainOptions{.measure = Measure::edge, .iterations = 4, .power = 0.5f, .attack = 0.2f}).ok());
}

}  // namespace
}  // namespace wr
