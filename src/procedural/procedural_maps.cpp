#include "wrinkles/procedural_maps.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <vector>

namespace wr {
namespace {

constexpr double kTau = 2.0 * std::numbers::pi;

double hash(int x, int y) {  // in [0, 1)
  uint32_t h = uint32_t(x) * 374761393u + uint32_t(y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return double((h ^ (h >> 16)) & 0xffffffu) / double(0x1000000);
}

double smooth(double t) { return t * t * (3 - 2 * t); }

// Value noise on a lattice of `cells` per unit, wrapping at 1 so maps tile.
double noise(double u, double v, int cells) {
  const double x = u * cells, y = v * cells;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = smooth(x - x0), fy = smooth(y - y0);
  auto at = [&](int i, int j) { return hash(((i % cells) + cells) % cells, ((j % cells) + cells) % cells); };
  const double a = at(x0, y0), b = at(x0 + 1, y0), c = at(x0, y0 + 1), d = at(x0 + 1, y0 + 1);
  return (a + (b - a) * fx) * (1 - fy) + (c + (d - c) * fx) * fy;
}

double gauss(double u, double v, double cu, double cv, double su, double sv) {
  const double a = (u - cu) / su, b = (v - cv) / sv;
  return std::exp(-(a * a + b * b));
}

// Soft ellipse: 1 inside, 0 outside, a smooth edge `edge` wide (in units of the radius).
double blob(double u, double v, double cu, double cv, double ru, double rv, double edge = 0.35) {
  const double a = (u - cu) / ru, b = (v - cv) / rv, r = std::sqrt(a * a + b * b);
  return 1.0 - smooth(std::clamp((r - (1.0 - edge)) / edge, 0.0, 1.0));
}

// Height at (u, v) and the strength that turns its texel slopes into normals.
double height(MapPattern p, double u, double v) {
  switch (p) {
    case MapPattern::sleeve_base:
      return 0.5 * std::sin(kTau * 96 * u) * std::sin(kTau * 64 * v) + 0.6 * noise(u, v, 128);
    case MapPattern::sleeve_stretch: {
      const double envelope = gauss(0, v, 0, 0.5, 1, 0.2);
      return envelope *
             (0.6 * std::sin(kTau * (40 * u + 0.4 * std::sin(kTau * 3 * v))) + 0.3 * noise(u, v, 96));
    }
    case MapPattern::sleeve_compress: {
      const double envelope = gauss(0, v, 0, 0.5, 1, 0.17);
      const double folds = std::sin(kTau * (13 * v + 0.25 * std::sin(kTau * 2 * u)) + 1.2 * noise(u, v, 8));
      return envelope * (1.0 + folds) * 2.0;
    }
    case MapPattern::sleeve_compress_u: {
      const double envelope = gauss(0, v, 0, 0.5, 1, 0.14);
      const double folds = std::sin(kTau * (18 * u + 0.2 * std::sin(kTau * 3 * v)) + 1.0 * noise(u, v, 8));
      return envelope * (1.0 + folds) * 2.0;
    }
    case MapPattern::face_base: {
      // Pores: one pit per cell of a jittered 90 x 90 grid, plus a soft grain.
      const int cells = 90;
      const int cx = int(u * cells), cy = int(v * cells);
      double h = 0.25 * noise(u, v, 160);
      for (int j = cy - 1; j <= cy + 1; ++j)
        for (int i = cx - 1; i <= cx + 1; ++i) {
          const double pu = (i + 0.2 + 0.6 * hash(i, j)) / cells,
                       pv = (j + 0.2 + 0.6 * hash(j + 977, i)) / cells;
          const double r = (0.12 + 0.1 * hash(i + 31, j + 7)) / cells;
          h -= 0.9 * gauss(u, v, pu, pv, r, r);
        }
      return h;
    }
    case MapPattern::face_stretch: {
      const double forehead = blob(u, v, 0.5, 0.22, 0.36, 0.15, 0.5);
      const double crows = blob(u, v, 0.17, 0.42, 0.06, 0.06, 0.6) + blob(u, v, 0.83, 0.42, 0.06, 0.06, 0.6);
      return forehead * 1.6 *
                 std::sin(kTau * (30 * v + 0.6 * std::sin(kTau * 1.5 * u)) + 2 * noise(u, v, 6)) +
             crows * 0.8 * std::sin(kTau * 60 * (v - 0.42) + 8 * (u - 0.5));
    }
    case MapPattern::face_squint: {
      const double nose = blob(u, v, 0.5, 0.5, 0.08, 0.07, 0.5);
      const double lids = blob(u, v, 0.33, 0.47, 0.09, 0.035, 0.6) + blob(u, v, 0.67, 0.47, 0.09, 0.035, 0.6);
      return nose * 1.6 * std::sin(kTau * 38 * v + 3 * (u - 0.5)) + lids * 0.9 * std::sin(kTau * 55 * v);
    }
    case MapPattern::generic_stretch:
      return 0.5 * std::sin(kTau * (16 * v + 0.35 * std::sin(kTau * 2 * u))) +
             0.3 * std::sin(kTau * (11 * u + 0.3 * std::sin(kTau * 3 * v))) + 0.5 * noise(u, v, 40);
    case MapPattern::generic_compress: {
      const double folds = std::sin(kTau * (5 * v + 0.3 * std::sin(kTau * u)) + 1.5 * noise(u, v, 3));
      return (1.0 + folds) * (0.55 + 0.45 * noise(u, v, 2)) * 2.0;
    }
    case MapPattern::face_compress: {
      const double frown = blob(u, v, 0.5, 0.36, 0.07, 0.08, 0.5);
      const double brows = blob(u, v, 0.32, 0.3, 0.13, 0.05, 0.6) + blob(u, v, 0.68, 0.3, 0.13, 0.05, 0.6);
      const double chin = blob(u, v, 0.5, 0.89, 0.14, 0.07, 0.5);
      return frown * 1.8 * std::sin(kTau * 45 * (u - 0.5)) + brows * 1.0 * std::sin(kTau * 28 * v) +
             chin * 2.2 * (noise(u, v, 40) - 0.5);
    }
  }
  return 0;
}

double strength(MapPattern p) {
  switch (p) {
    case MapPattern::sleeve_base:
      return 1.0;
    case MapPattern::sleeve_stretch:
      return 1.5;
    case MapPattern::sleeve_compress:
      return 2.5;
    case MapPattern::sleeve_compress_u:
      return 2.5;
    case MapPattern::face_base:
      return 0.8;
    case MapPattern::face_stretch:
      return 1.8;
    case MapPattern::face_compress:
      return 2.4;
    case MapPattern::face_squint:
      return 2.0;
    case MapPattern::generic_stretch:
      return 3.0;
    case MapPattern::generic_compress:
      return 8.0;
  }
  return 1;
}

}  // namespace

void procedural_normal_map(uint8_t* rgb, uint32_t size, MapPattern pattern) {
  assert(size >= 4);
  std::vector<double> h(size_t(size) * size);
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x)
      h[size_t(y) * size + x] = height(pattern, (x + 0.5) / size, (y + 0.5) / size);
  // Slopes per unit of UV (central differences over two texels), times strength / 500: the same
  // normals at any resolution.
  const double k = strength(pattern) * 0.002 * size / 2.0;
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      auto at = [&](uint32_t i, uint32_t j) {
        return h[size_t((j + size) % size) * size + (i + size) % size];
      };
      const double du = (at(x + 1, y) - at(x - 1, y)) * k, dv = (at(x, y + 1) - at(x, y - 1)) * k;
      // +X along +u; +Y up the image, i.e. along -v: n = (-dh/du, +dh/dv, 1) normalised.
      double n[3] = {-du, dv, 1.0};
      const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int c = 0; c < 3; ++c)
        rgb[(size_t(y) * size + x) * 3 + c] = uint8_t(std::lround((n[c] / l * 0.5 + 0.5) * 255));
    }
}

void face_region_masks(uint8_t* rgba, uint32_t size, uint8_t* second) {
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const double m[4] = {blob(u, v, 0.29, 0.26, 0.2, 0.17) * (u < 0.5 ? 1.0 : 0.0),
                           blob(u, v, 0.71, 0.26, 0.2, 0.17) * (u >= 0.5 ? 1.0 : 0.0),
                           blob(u, v, 0.5, 0.37, 0.085, 0.08), blob(u, v, 0.5, 0.89, 0.16, 0.08)};
      for (int c = 0; c < 4; ++c)
        rgba[(size_t(y) * size + x) * 4 + c] = uint8_t(std::lround(std::clamp(m[c], 0.0, 1.0) * 255));
      if (!second) continue;
      const double nose =
          std::max(blob(u, v, 0.5, 0.5, 0.1, 0.09),
                   std::max(blob(u, v, 0.33, 0.47, 0.11, 0.05), blob(u, v, 0.67, 0.47, 0.11, 0.05)));
      uint8_t* o = &second[(size_t(y) * size + x) * 4];
      o[0] = uint8_t(std::lround(std::clamp(nose, 0.0, 1.0) * 255));
      o[1] = o[2] = o[3] = 0;
    }
}

void procedural_face_layer(uint8_t* out, uint32_t size, FaceLayer layer) {
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const double mottle = noise(u, v, 24) - 0.5;
      // Where the compress pose bunches the skin: the frown, the brows, the chin.
      const double bunched = std::clamp(
          blob(u, v, 0.5, 0.36, 0.09, 0.1, 0.6) + blob(u, v, 0.32, 0.3, 0.15, 0.07, 0.7) +
              blob(u, v, 0.68, 0.3, 0.15, 0.07, 0.7) + 0.6 * blob(u, v, 0.5, 0.89, 0.16, 0.08, 0.6),
          0.0, 1.0);
      const size_t i = size_t(y) * size + x;
      double rgb[3] = {222 + 10 * mottle, 170 + 8 * mottle,
                       148 + 8 * mottle};  // sRGB codes of a warm skin tone
      switch (layer) {
        case FaceLayer::compress_color:
          rgb[0] += 12 * bunched, rgb[1] -= 40 * bunched, rgb[2] -= 32 * bunched;  // flushed
          [[fallthrough]];
        case FaceLayer::color:
          for (int c = 0; c < 3; ++c)
            out[3 * i + size_t(c)] = uint8_t(std::lround(std::clamp(rgb[c], 0.0, 255.0)));
          break;
        case FaceLayer::occlusion:
          out[i] = uint8_t(std::lround(245 + 10 * mottle));
          break;
        case FaceLayer::compress_occlusion: {
          // The folds' valleys: where the compress height field is low, inside the bunched areas.
          const double h = height(MapPattern::face_compress, u, v);
          out[i] = uint8_t(std::lround(
              std::clamp(245 + 10 * mottle - 150 * bunched * std::clamp(-h, 0.0, 1.0), 0.0, 255.0)));
          break;
        }
      }
    }
}

}  // namespace wr
