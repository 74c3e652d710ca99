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
    case MapPattern::generic_stretch:
      return 0.5 * std::sin(kTau * (16 * v + 0.35 * std::sin(kTau * 2 * u))) +
             0.3 * std::sin(kTau * (11 * u + 0.3 * std::sin(kTau * 3 * v))) + 0.5 * noise(u, v, 40);
    case MapPattern::generic_compress: {
      const double folds = std::sin(kTau * (5 * v + 0.3 * std::sin(kTau * u)) + 1.5 * noise(u, v, 3));
      return (1.0 + folds) * (0.55 + 0.45 * noise(u, v, 2)) * 2.0;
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

}  // namespace wr
