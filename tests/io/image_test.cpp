// The one image reader (io/image.h): PNG and JPEG by their first bytes. JPEG files are written here
// with stb_image_write at quality 100 (an independent encoder path), so decoded codes must come back
// within a few codes of what was encoded; the 8 x 8 flat blocks used make that exact but for rounding.
#include "wrinkles/io/image.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <fstream>

#include <zlib.h>

#include "../temp_folder.h"

namespace wr::io {
namespace {

using test::TempFolder;

void write_jpeg(const std::string& path, int w, int h, int channels, const std::vector<uint8_t>& pixels) {
  std::ofstream out(path, std::ios::binary);
  stbi_write_jpg_to_func(
      [](void* ctx, void* data, int size) {
        static_cast<std::ofstream*>(ctx)->write(static_cast<char*>(data), size);
      },
      &out, w, h, channels, pixels.data(), 100);
}

TEST(Image, JpegAndPngReadTheSamePixels) {
  TempFolder dir;
  // Four flat 8 x 8 blocks of a normal map: flat (128,128,255) and three tilted normals.
  const uint8_t colours[4][3] = {{128, 128, 255}, {200, 128, 230}, {128, 60, 220}, {90, 170, 235}};
  std::vector<uint8_t> rgb(16 * 16 * 3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c) rgb[size_t(3 * (16 * y + x) + c)] = colours[(y / 8) * 2 + x / 8][c];
  write_jpeg(dir / "n.jpg", 16, 16, 3, rgb);
  ASSERT_EQ(write_png(dir / "n.png", {rgb.data(), 16, 16, 3, 8, 0}).message, "");
  Image jpeg, png;
  ASSERT_EQ(read_image(dir / "n.jpg", jpeg).message, "");
  ASSERT_EQ(read_image(dir / "n.png", png).message, "");
  EXPECT_EQ(jpeg.width, 16u);
  EXPECT_EQ(jpeg.height, 16u);
  EXPECT_EQ(jpeg.channels, 3u);
  EXPECT_EQ(jpeg.bits, 8u);
  ASSERT_EQ(png.pixels, rgb);
  ASSERT_EQ(jpeg.pixels.size(), rgb.size());
  int worst = 0;
  for (size_t i = 0; i < rgb.size(); ++i)
    worst = std::max(worst, std::abs(int(jpeg.pixels[i]) - int(rgb[i])));
  EXPECT_LE(worst, 3);  // JPEG at quality 100 on flat blocks: colour-space rounding only
  // The name does not matter, the bytes do: a JPEG called .png reads as JPEG.
  std::filesystem::copy_file(dir / "n.jpg", dir / "really-a-jpeg.png");
  Image renamed;
  ASSERT_EQ(read_image(dir / "really-a-jpeg.png", renamed).message, "");
  EXPECT_EQ(renamed.pixels, jpeg.pixels);
}

TEST(Image, GrayInputJpegMaskReadsWhite) {
  // stb_image_write stores even one-channel input as three-component YCbCr; the reader keeps what the
  // file stores (3 channels), all white.
  TempFolder dir;
  std::vector<uint8_t> gray(8 * 8, 255);
  write_jpeg(dir / "m.jpg", 8, 8, 1, gray);
  Image mask;
  ASSERT_EQ(read_image(dir / "m.jpg", mask).message, "");
  EXPECT_EQ(mask.pixels.size(), size_t(8 * 8) * mask.channels);
  for (uint8_t v : mask.pixels) EXPECT_GE(v, 253);
}

TEST(Image, BrokenFilesSayWhy) {
  TempFolder dir;
  std::vector<uint8_t> rgb(64 * 64 * 3, 100);
  write_jpeg(dir / "full.jpg", 64, 64, 3, rgb);
  std::ifstream in(dir / "full.jpg", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.jpg", std::ios::binary).write(bytes.data(), 40);  // header only
  std::ofstream(dir / "text.jpg") << "hello";
  Image img;
  EXPECT_EQ(read_image(dir / "text.jpg", img).message, dir / "text.jpg" + ": not a PNG or JPEG file");
  EXPECT_EQ(read_image(dir / "text.jpg", img).code, Result::unknown_format);
  EXPECT_EQ(read_image(dir / "cut.jpg", img).code, Result::invalid_data);
  EXPECT_EQ(read_image(dir / "missing.jpg", img).code, Result::file_not_found);
  EXPECT_EQ(write_image(dir / "x.tga", {rgb.data(), 64, 64, 3, 8, 0}).code, Result::unknown_format);
  const std::string cut = read_image(dir / "cut.jpg", img).message;
  EXPECT_EQ(cut.rfind(dir / "cut.jpg" + ": ", 0), 0u) << cut;
  EXPECT_TRUE(img.pixels.empty());
  EXPECT_EQ(read_image(dir.path.string(), img).message, dir.path.string() + ": is a folder, not a file");
  EXPECT_EQ(read_image(dir / "missing.jpg", img).message.rfind(dir / "missing.jpg" + ": cannot open", 0), 0u);
  // Too many pixels: refused from the header, before decoding.
  EXPECT_EQ(read_image(dir / "full.jpg", img, 64 * 63).message,
            dir / "full.jpg" + ": image too large (64x64 is 4096 pixels; the limit is 4032)");
}

// A PNG whose header claims `w` x `h` (colour type `color`, `depth` bits) and whose data is a few
// bytes of a zlib stream: what a truncated file or a decompression bomb looks like from its header.
std::string png_header_only(const TempFolder& dir, const char* name, uint32_t w, uint32_t h, uint8_t depth,
                            uint8_t color) {
  auto be32 = [](std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xff);
  };
  auto chunk = [&](std::string& out, const char* type, const std::string& data) {
    be32(out, uint32_t(data.size()));
    const std::string body = std::string(type, 4) + data;
    out += body;
    be32(out, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
  };
  std::string ihdr;
  be32(ihdr, w);
  be32(ihdr, h);
  ihdr += char(depth);
  ihdr += char(color);
  ihdr += std::string(3, '\0');
  std::string png = "\x89PNG\r\n\x1a\n";
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", std::string("\x78\x9c\x03\x00", 4));
  chunk(png, "IEND", "");
  const std::string path = dir / name;
  std::ofstream(path, std::ios::binary) << png;
  return path;
}

TEST(Image, DecodedSizesHaveABudgetCheckedFromTheHeader) {
  // 16384 x 16384 RGBA16 is 2^28 pixels (at the pixel limit) but 2 GiB decoded: over the 1 GiB
  // budget. 8192 x 8192 RGB8 (192 MiB) from a file of 61 bytes is past 2048 to 1. A 2000 x 2000
  // RGBA8 (16 MB, under 64 MiB) from the same few bytes is decoded (and found truncated).
  TempFolder dir;
  Image img;
  const std::string big = png_header_only(dir, "big16.png", 16384, 16384, 16, 6);
  EXPECT_EQ(read_image(big, img).message,
            big + ": image too large (16384x16384 decodes to 2147483648 bytes; the limit is 1073741824)");
  EXPECT_EQ(read_image(big, img).code, Result::too_large);
  const std::string bomb = png_header_only(dir, "bomb.png", 8192, 8192, 8, 2);
  EXPECT_EQ(
      read_image(bomb, img).message,
      bomb +
          ": its header claims 8192x8192 (201326592 bytes decoded) from a file of 61 bytes, more than 2048 to 1: a truncated file or a decompression bomb");
  const std::string small = png_header_only(dir, "small.png", 2000, 2000, 8, 6);
  const Status s = read_image(small, img);
  EXPECT_EQ(s.code, Result::invalid_data) << s.message;
  EXPECT_TRUE(img.pixels.empty());
}

}  // namespace
}  // namespace wr::io
