// Text drawn into RGBA8 images (the demo's contact-sheet labels), with stb_truetype (Debian's
// libstb-dev) and a packaged font (fonts-dejavu-core).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wr::tools {

class Font {
 public:
  // Loads a TrueType file; "" or the reason.
  std::string load(const std::string& path);
  bool loaded() const { return !bytes_.empty(); }
  // Draws `text` (ASCII/Latin-1) with its baseline at y, left edge at x, `pixels` tall, blended over
  // the image in `rgb`.
  void draw(std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, int x, int y,
            const std::string& text, float pixels, const uint8_t rgb[3]) const;
  // How far draw() advances the pen over `text` at `pixels` tall (0 when no font is loaded).
  float width(const std::string& text, float pixels) const;

 private:
  std::vector<unsigned char> bytes_;
  std::vector<unsigned char> info_;  // stbtt_fontinfo, kept opaque here
};

// The default font's path (DejaVu Sans from fonts-dejavu-core).
const char* default_font_path();

}  // namespace wr::tools
