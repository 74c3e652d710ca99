#include "label.h"

#include <stb_truetype.h>

#include <cmath>
#include <fstream>
#include <iterator>

namespace wr::tools {

const char* default_font_path() { return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"; }

std::string Font::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the font (install fonts-dejavu-core)";
  bytes_.assign(std::istreambuf_iterator<char>(in), {});
  info_.assign(sizeof(stbtt_fontinfo), 0);
  auto* info = reinterpret_cast<stbtt_fontinfo*>(info_.data());
  if (bytes_.empty() || !stbtt_InitFont(info, bytes_.data(), stbtt_GetFontOffsetForIndex(bytes_.data(), 0))) {
    bytes_.clear();
    return path + ": not a TrueType font";
  }
  return "";
}

float Font::width(const std::string& text, float pixels) const {
  if (!loaded()) return 0;
  const auto* info = reinterpret_cast<const stbtt_fontinfo*>(info_.data());
  const float scale = stbtt_ScaleForPixelHeight(info, pixels);
  float pen = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const int c = static_cast<unsigned char>(text[i]);
    int advance = 0, bearing = 0;
    stbtt_GetCodepointHMetrics(info, c, &advance, &bearing);
    pen += float(advance) * scale;
    if (i + 1 < text.size())
      pen += scale * float(stbtt_GetCodepointKernAdvance(info, c, static_cast<unsigned char>(text[i + 1])));
  }
  return pen;
}

void Font::draw(std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, int x, int y,
                const std::string& text, float pixels, const uint8_t rgb[3]) const {
  if (!loaded()) return;
  const auto* info = reinterpret_cast<const stbtt_fontinfo*>(info_.data());
  const float scale = stbtt_ScaleForPixelHeight(info, pixels);
  float pen = float(x);
  for (size_t i = 0; i < text.size(); ++i) {
    const int c = static_cast<unsigned char>(text[i]);
    int advance = 0, bearing = 0;
    stbtt_GetCodepointHMetrics(info, c, &advance, &bearing);
    int w = 0, h = 0, ox = 0, oy = 0;
    unsigned char* glyph =
        stbtt_GetCodepointBitmapSubpixel(info, scale, scale, pen - std::floor(pen), 0, c, &w, &h, &ox, &oy);
    for (int gy = 0; gy < h; ++gy)
      for (int gx = 0; gx < w; ++gx) {
        const int px = int(std::floor(pen)) + ox + gx, py = y + oy + gy;
        if (px < 0 || py < 0 || px >= int(width) || py >= int(height)) continue;
        const float a = glyph[gy * w + gx] / 255.0f;
        uint8_t* p = &rgba[(size_t(py) * width + size_t(px)) * 4];
        for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(p[k] * (1 - a) + rgb[k] * a));
      }
    stbtt_FreeBitmap(glyph, nullptr);
    pen += float(advance) * scale;
    if (i + 1 < text.size())
      pen += scale * float(stbtt_GetCodepointKernAdvance(info, c, static_cast<unsigned char>(text[i + 1])));
  }
}

}  // namespace wr::tools
