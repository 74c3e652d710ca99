// Text labels (tools/label.cpp, stb_truetype): drawn inside the box they are given, in the colour
// asked for, and nothing without a font.
#include "../../tools/label.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace wr::tools {
namespace {

TEST(Label, TextIsDrawnWhereAndInTheColourAsked) {
  Font font;
  if (!std::filesystem::exists(default_font_path()))
    GTEST_SKIP() << "no " << default_font_path() << " (fonts-dejavu-core)";
  ASSERT_EQ(font.load(default_font_path()), "");
  ASSERT_TRUE(font.loaded());
  const uint32_t w = 200, h = 40;
  std::vector<uint8_t> rgba(size_t(w) * h * 4, 0);
  for (size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  const uint8_t red[3] = {255, 0, 0};
  font.draw(rgba, w, h, 10, 30, "Wrinkles", 20, red);
  size_t inked = 0, outside = 0, not_red = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const uint8_t* p = &rgba[(size_t(y) * w + x) * 4];
      if (p[0] == 0) continue;
      ++inked;
      outside +=
          x < 10 || y > 30 + 6 || y < 30 - 20;  // left of the start, below the descenders, above the ascent
      not_red += p[1] != 0 || p[2] != 0;
    }
  EXPECT_GT(inked, 100u);
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(not_red, 0u);  // blended over black: only the red channel grows
}

TEST(Label, AMissingFontSaysWhyAndDrawsNothing) {
  Font font;
  const std::string error = font.load("/nonexistent/font.ttf");
  EXPECT_NE(error, "");
  EXPECT_FALSE(font.loaded());
  std::vector<uint8_t> rgba(16 * 16 * 4, 0);
  const uint8_t white[3] = {255, 255, 255};
  font.draw(rgba, 16, 16, 0, 12, "x", 12, white);
  EXPECT_EQ(std::count(rgba.begin(), rgba.end(), 0), long(rgba.size()));
}

}  // namespace
}  // namespace wr::tools
