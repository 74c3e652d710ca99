// The weights heat map on the CPU, the same table as the shaders' (include/wrinkles/wrinkles_shared.h:
// ColorBrewer's RdBu, blue stretch at -1, white 0, red compress at +1), and its legend bar.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "label.h"
#include "wrinkles/wrinkles_shared.h"

namespace wr::tools {

// s in [-1, 1] to 8-bit sRGB, interpolated between the table's entries (entry k at s = k / 5 - 1).
inline void diverging(float s, uint8_t* rgb) {
  static const double table[WR_DIVERGING_COUNT][3] = {{WR_DIVERGING_0}, {WR_DIVERGING_1}, {WR_DIVERGING_2},
                                                      {WR_DIVERGING_3}, {WR_DIVERGING_4}, {WR_DIVERGING_5},
                                                      {WR_DIVERGING_6}, {WR_DIVERGING_7}, {WR_DIVERGING_8},
                                                      {WR_DIVERGING_9}, {WR_DIVERGING_10}};
  const float x = (std::clamp(std::isnan(s) ? 0.0f : s, -1.0f, 1.0f) + 1.0f) * 5.0f;
  const int k = std::min(int(std::floor(x)), WR_DIVERGING_COUNT - 2);
  const float t = x - float(k);
  for (int c = 0; c < 3; ++c)
    rgb[c] = uint8_t(std::lround(255.0 * (table[k][c] + (table[k + 1][c] - table[k][c]) * double(t))));
}

// A legend in the bottom-left corner of an RGBA8 image: the bar from -1 to +1 with "stretch" and
// "compress" under its ends and "0" in the middle (text when `font` is loaded). The bar is a third of
// the width (at most 256 pixels) but never narrower than its labels with a gap between each; where
// the image cannot hold them the labels shrink to "-1", "0" and "+1". Images smaller than 160 x 64
// get none.
inline void draw_legend(std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, const Font* font) {
  if (width < 160 || height < 64) return;
  const bool text = font && font->loaded();
  std::string left = "-1 stretch", right = "compress +1";
  auto needed = [&] {
    return text ? uint32_t(std::ceil(font->width(left, 13) + font->width("0", 13) + font->width(right, 13))) +
                      24
                : 0u;
  };
  if (needed() > width - 24) {
    left = "-1";
    right = "+1";
  }
  const uint32_t bar_w = std::min(width - 24, std::max(std::min<uint32_t>(256, width / 3), needed())),
                 bar_h = 10, x0 = 12, y0 = height - 34;
  for (uint32_t y = y0 - 1; y < y0 + bar_h + 1; ++y)
    for (uint32_t x = x0 - 1; x < x0 + bar_w + 1; ++x) {
      uint8_t* p = &rgba[(size_t(y) * width + x) * 4];
      const bool edge = y == y0 - 1 || y == y0 + bar_h || x == x0 - 1 || x == x0 + bar_w;
      if (edge)
        p[0] = p[1] = p[2] = 200;
      else
        diverging(2.0f * (float(x - x0) + 0.5f) / float(bar_w) - 1.0f, p);
      p[3] = 255;
    }
  if (!text) return;
  const uint8_t white[3] = {230, 230, 230};
  const int baseline = int(y0 + bar_h + 16);
  font->draw(rgba, width, height, int(x0), baseline, left, 13, white);
  font->draw(rgba, width, height, int(float(x0 + bar_w / 2) - font->width("0", 13) / 2), baseline, "0", 13,
             white);
  font->draw(rgba, width, height, int(float(x0 + bar_w) - font->width(right, 13)), baseline, right, 13,
             white);
}

}  // namespace wr::tools
