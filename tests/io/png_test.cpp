#include "wrinkles/io/png.h"

#include <png.h>

#include "../temp_folder.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

namespace wr::io {
namespace {

namespace fs = std::filesystem;

using TempDir = test::TempFolder;

Image random_image(uint32_t w, uint32_t h, uint32_t channels, uint32_t bits, unsigned seed) {
  Image img{w, h, channels, bits, {}};
  img.pixels.resize(size_t(w) * h * channels * bits / 8);
  std::mt19937 rng(seed);
  for (uint8_t& b : img.pixels) b = uint8_t(rng());
  return img;
}

TEST(Png, RoundTripsEveryLayoutAndDepth) {
  TempDir dir;
  for (uint32_t bits : {8u, 16u})
    for (uint32_t channels = 1; channels <= 4; ++channels) {
      const Image img = random_image(37, 11, channels, bits, channels * bits);
      const std::string path = dir / "img.png";
      ASSERT_EQ(write_png(path, img.view()).message, "");
      Image back;
      ASSERT_EQ(read_png(path, back).message, "");
      EXPECT_EQ(back.width, 37u);
      EXPECT_EQ(back.height, 11u);
      EXPECT_EQ(back.channels, channels);
      EXPECT_EQ(back.bits, bits);
      EXPECT_EQ(back.pixels, img.pixels) << channels << " channels, " << bits << " bits";
    }
}

// Our writer stores native uint16 samples big-endian, as PNG requires: read the file back with
// libpng itself, without any swap, and look at the bytes; then our reader gives the integers back.
TEST(Png, SixteenBitSamplesAreNativeIntegers) {
  TempDir dir;
  Image img{2, 1, 1, 16, {}};
  img.pixels.resize(4);
  reinterpret_cast<uint16_t*>(img.pixels.data())[0] = 0x1234;
  reinterpret_cast<uint16_t*>(img.pixels.data())[1] = 0xfedc;
  ASSERT_EQ(write_png(dir / "a.png", img.view()).message, "");
  png_image raw{};
  raw.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&raw, (dir / "a.png").c_str()));
  EXPECT_EQ(raw.format & PNG_FORMAT_FLAG_LINEAR, PNG_FORMAT_FLAG_LINEAR);  // a 16-bit file
  png_image_free(&raw);
  FILE* f = std::fopen((dir / "a.png").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_read_info(png, info);
  uint8_t row[4];
  png_read_row(png, row, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  EXPECT_EQ(row[0], 0x12);
  EXPECT_EQ(row[1], 0x34);
  EXPECT_EQ(row[2], 0xfe);
  Image back;
  ASSERT_EQ(read_png(dir / "a.png", back).message, "");
  EXPECT_EQ(reinterpret_cast<const uint16_t*>(back.pixels.data())[0], 0x1234);
  EXPECT_EQ(reinterpret_cast<const uint16_t*>(back.pixels.data())[1], 0xfedc);
}

TEST(Png, ErrorsNameTheFileAndTheCause) {
  TempDir dir;
  Image img;
  EXPECT_EQ(read_png(dir / "missing.png", img).message,
            dir / "missing.png" + ": cannot open (No such file or directory)");
  std::ofstream(dir / "empty.png").close();
  EXPECT_EQ(read_png(dir / "empty.png", img).message, dir / "empty.png" + ": empty file");
  std::ofstream(dir / "text.png") << "this is not a picture at all";
  EXPECT_EQ(read_png(dir / "text.png", img).message, dir / "text.png" + ": not a PNG file");

  // Truncated: a valid file cut short at several places.
  const Image good = random_image(64, 64, 3, 8, 1);
  ASSERT_EQ(write_png(dir / "good.png", good.view()).message, "");
  std::ifstream in(dir / "good.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (size_t keep : {size_t(12), size_t(40), bytes.size() / 2, bytes.size() - 13}) {
    std::ofstream(dir / "cut.png", std::ios::binary).write(bytes.data(), std::streamsize(keep));
    const std::string error = read_png(dir / "cut.png", img).message;
    EXPECT_EQ(error.rfind(dir / "cut.png" + ": ", 0), 0u) << error;
    EXPECT_NE(error, "");
    EXPECT_EQ(error.find('\n'), std::string::npos);
    EXPECT_TRUE(img.pixels.empty());
  }
  // Garbage after a valid signature.
  std::string garbage = bytes.substr(0, 8) + std::string(200, '\x5a');
  std::ofstream(dir / "garbage.png", std::ios::binary) << garbage;
  EXPECT_NE(read_png(dir / "garbage.png", img).message, "");
}

TEST(Png, ErrorCodesSayWhatKindOfFailure) {
  // The machine-readable side of the same failures (status.h): a caller can branch on these.
  TempDir dir;
  Image img;
  EXPECT_EQ(read_png(dir / "missing.png", img).code, Result::file_not_found);
  EXPECT_EQ(read_png(dir.path, img).code, Result::io_error);  // a folder
  std::ofstream(dir / "empty.png").close();
  EXPECT_EQ(read_png(dir / "empty.png", img).code, Result::data_too_short);
  std::ofstream(dir / "text.png") << "this is not a picture at all";
  EXPECT_EQ(read_png(dir / "text.png", img).code, Result::unknown_format);
  const Image good = random_image(64, 64, 3, 8, 1);
  ASSERT_TRUE(write_png(dir / "good.png", good.view()));
  std::ifstream in(dir / "good.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.png", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  EXPECT_EQ(read_png(dir / "cut.png", img).code, Result::data_too_short);
  EXPECT_EQ(read_png(dir / "good.png", img, 100).code, Result::too_large);
  // A chunk whose length claims 0x5a5a5a5a bytes runs past the end: truncated, not malformed.
  std::ofstream(dir / "garbage.png", std::ios::binary) << bytes.substr(0, 8) + std::string(200, '\x5a');
  EXPECT_EQ(read_png(dir / "garbage.png", img).code, Result::data_too_short);
  // A whole IHDR chunk (13 bytes) holding zeros and a wrong CRC: malformed.
  std::ofstream(dir / "bad-header.png", std::ios::binary)
      << bytes.substr(0, 8) + std::string("\0\0\0\x0dIHDR", 8) + std::string(17, '\0') +
             std::string(64, '\0');
  EXPECT_EQ(read_png(dir / "bad-header.png", img).code, Result::invalid_data);
  EXPECT_EQ(write_png(dir / "nothing.png", ImageView{}).code, Result::invalid_argument);
  EXPECT_EQ(write_png(dir / "no-such-folder/x.png", good.view()).code, Result::io_error);
  EXPECT_EQ(read_png(dir / "good.png", img).code, Result::ok);
}

TEST(Png, RefusesHugeImagesBeforeAllocating) {
  TempDir dir;
  const Image img = random_image(100, 100, 1, 8, 2);
  ASSERT_EQ(write_png(dir / "big.png", img.view()).message, "");
  Image back;
  EXPECT_EQ(read_png(dir / "big.png", back, 5000).message,
            dir / "big.png" + ": image too large (100x100 is 10000 pixels; the limit is 5000)");
}

TEST(Png, FailedWritesLeaveNothingBehind) {
  TempDir dir;
  const Image img = random_image(8, 8, 3, 8, 3);
  const std::string error = write_png(dir / "no-such-folder/out.png", img.view()).message;
  EXPECT_EQ(error.rfind(dir / "no-such-folder/out.png: cannot write", 0), 0u) << error;
  // A full disk, simulated with a file-size limit: writes past 2000 bytes fail with EFBIG.
  {
    struct rlimit saved;
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
    const auto previous = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = saved;
    small.rlim_cur = 2000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    const std::string full = write_png(dir / "full.png", random_image(256, 256, 3, 8, 5).view()).message;
    setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previous);
    EXPECT_NE(full.find("write failed"), std::string::npos) << full;
    EXPECT_FALSE(fs::exists(dir / "full.png"));
  }
  EXPECT_EQ(dir.temporaries(), 0u);
  // Overwriting keeps the old file until the new one is complete, and leaves no temporary file.
  ASSERT_EQ(write_png(dir / "x.png", img.view()).message, "");
  ASSERT_EQ(write_png(dir / "x.png", random_image(4, 4, 1, 8, 4).view()).message, "");
  Image back;
  ASSERT_EQ(read_png(dir / "x.png", back).message, "");
  EXPECT_EQ(back.width, 4u);
  EXPECT_EQ(dir.temporaries(), 0u);
}

}  // namespace
}  // namespace wr::io

// Files in the layouts our writer never makes, written by libpng itself: palette (with and without
// transparency), low-bit gray, Adam7 interlacing. The reader expands them as documented.

namespace wr::io {
namespace {

struct PngSpec {
  int color_type, bit_depth, interlace;
  bool trns;
};

void write_special(const std::string& path, const PngSpec& spec, uint32_t w, uint32_t h,
                   const std::vector<uint8_t>& packed_rows) {
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, spec.bit_depth, spec.color_type, spec.interlace, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (spec.color_type == PNG_COLOR_TYPE_PALETTE) {
    png_color palette[4] = {{0, 0, 0}, {255, 0, 0}, {0, 255, 0}, {10, 20, 30}};
    png_set_PLTE(png, info, palette, 4);
    if (spec.trns) {
      png_byte alpha[4] = {0, 128, 255, 255};
      png_set_tRNS(png, info, alpha, 4, nullptr);
    }
  }
  png_write_info(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  std::vector<png_bytep> rows(h);
  for (uint32_t y = 0; y < h; ++y) rows[y] = const_cast<png_bytep>(packed_rows.data() + y * row_bytes);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

TEST(Png, ReadsPaletteLowBitGrayAndInterlacedFiles) {
  TempDir dir;
  // 4 x 2 palette image, 8-bit indices 0..3 then 3..0.
  const std::vector<uint8_t> indices = {0, 1, 2, 3, 3, 2, 1, 0};
  write_special(dir / "pal.png", {PNG_COLOR_TYPE_PALETTE, 8, PNG_INTERLACE_NONE, false}, 4, 2, indices);
  Image img;
  ASSERT_EQ(read_png(dir / "pal.png", img).message, "");
  EXPECT_EQ(img.channels, 3u);
  EXPECT_EQ(img.bits, 8u);
  EXPECT_EQ(std::vector<uint8_t>(img.pixels.begin(), img.pixels.begin() + 12),
            (std::vector<uint8_t>{0, 0, 0, 255, 0, 0, 0, 255, 0, 10, 20, 30}));
  write_special(dir / "pal_trns.png", {PNG_COLOR_TYPE_PALETTE, 8, PNG_INTERLACE_ADAM7, true}, 4, 2, indices);
  ASSERT_EQ(read_png(dir / "pal_trns.png", img).message, "");
  EXPECT_EQ(img.channels, 4u);
  EXPECT_EQ(img.pixels[3], 0u);    // index 0: alpha 0
  EXPECT_EQ(img.pixels[7], 128u);  // index 1: alpha 128
  EXPECT_EQ(img.pixels[4], 255u);  // red
  // 2-bit gray, 4 x 1: packed 0b00011011 = levels 0, 1, 2, 3 -> 0, 85, 170, 255.
  write_special(dir / "gray2.png", {PNG_COLOR_TYPE_GRAY, 2, PNG_INTERLACE_NONE, false}, 4, 1, {0x1b});
  ASSERT_EQ(read_png(dir / "gray2.png", img).message, "");
  EXPECT_EQ(img.channels, 1u);
  EXPECT_EQ(img.pixels, (std::vector<uint8_t>{0, 85, 170, 255}));
  // Interlaced 16-bit RGB, 3 x 3: the reader de-interlaces.
  std::vector<uint8_t> rgb16(3 * 3 * 6);
  for (size_t i = 0; i < rgb16.size(); i += 2)
    rgb16[i] = uint8_t(i), rgb16[i + 1] = uint8_t(255 - i);  // big-endian samples
  write_special(dir / "rgb16i.png", {PNG_COLOR_TYPE_RGB, 16, PNG_INTERLACE_ADAM7, false}, 3, 3, rgb16);
  ASSERT_EQ(read_png(dir / "rgb16i.png", img).message, "");
  EXPECT_EQ(img.bits, 16u);
  for (size_t s = 0; s < 27; ++s)
    EXPECT_EQ(reinterpret_cast<const uint16_t*>(img.pixels.data())[s],
              uint16_t(rgb16[2 * s] << 8 | rgb16[2 * s + 1]));
}

}  // namespace
}  // namespace wr::io
