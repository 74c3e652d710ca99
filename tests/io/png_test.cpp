#include "wrinkles/io/png.h"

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

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/wrinkles-png-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const char* name) const { return (path / name).string(); }
};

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
      ASSERT_EQ(write_png(path, img.view()), "");
      Image back;
      ASSERT_EQ(read_png(path, back), "");
      EXPECT_EQ(back.width, 37u);
      EXPECT_EQ(back.height, 11u);
      EXPECT_EQ(back.channels, channels);
      EXPECT_EQ(back.bits, bits);
      EXPECT_EQ(back.pixels, img.pixels) << channels << " channels, " << bits << " bits";
    }
}

TEST(Png, SixteenBitSamplesAreNativeIntegers) {
  TempDir dir;
  Image img{2, 1, 1, 16, {}};
  img.pixels.resize(4);
  reinterpret_cast<uint16_t*>(img.pixels.data())[0] = 0x1234;
  reinterpret_cast<uint16_t*>(img.pixels.data())[1] = 65535;
  ASSERT_EQ(write_png(dir / "a.png", img.view()), "");
  // PNG stores big-endian: the first sample's bytes in the file are 0x12 0x34 (after the zlib
  // stream is inflated, which we do not do here); reading back gives the same integers.
  Image back;
  ASSERT_EQ(read_png(dir / "a.png", back), "");
  EXPECT_EQ(reinterpret_cast<const uint16_t*>(back.pixels.data())[0], 0x1234);
  EXPECT_EQ(reinterpret_cast<const uint16_t*>(back.pixels.data())[1], 65535);
}

TEST(Png, ErrorsNameTheFileAndTheCause) {
  TempDir dir;
  Image img;
  EXPECT_EQ(read_png(dir / "missing.png", img), dir / "missing.png" + ": cannot open (No such file or directory)");
  std::ofstream(dir / "empty.png").close();
  EXPECT_EQ(read_png(dir / "empty.png", img), dir / "empty.png" + ": empty file");
  std::ofstream(dir / "text.png") << "this is not a picture at all";
  EXPECT_EQ(read_png(dir / "text.png", img), dir / "text.png" + ": not a PNG file");

  // Truncated: a valid file cut short at several places.
  const Image good = random_image(64, 64, 3, 8, 1);
  ASSERT_EQ(write_png(dir / "good.png", good.view()), "");
  std::ifstream in(dir / "good.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (size_t keep : {size_t(12), size_t(40), bytes.size() / 2, bytes.size() - 13}) {
    std::ofstream(dir / "cut.png", std::ios::binary).write(bytes.data(), std::streamsize(keep));
    const std::string error = read_png(dir / "cut.png", img);
    EXPECT_EQ(error.rfind(dir / "cut.png" + ": ", 0), 0u) << error;
    EXPECT_NE(error, "");
    EXPECT_EQ(error.find('\n'), std::string::npos);
    EXPECT_TRUE(img.pixels.empty());
  }
  // Garbage after a valid signature.
  std::string garbage = bytes.substr(0, 8) + std::string(200, '\x5a');
  std::ofstream(dir / "garbage.png", std::ios::binary) << garbage;
  EXPECT_NE(read_png(dir / "garbage.png", img), "");
}

TEST(Png, RefusesHugeImagesBeforeAllocating) {
  TempDir dir;
  const Image img = random_image(100, 100, 1, 8, 2);
  ASSERT_EQ(write_png(dir / "big.png", img.view()), "");
  Image back;
  EXPECT_EQ(read_png(dir / "big.png", back, 5000), dir / "big.png" + ": image too large");
}

TEST(Png, FailedWritesLeaveNothingBehind) {
  TempDir dir;
  const Image img = random_image(8, 8, 3, 8, 3);
  const std::string error = write_png(dir / "no-such-folder/out.png", img.view());
  EXPECT_EQ(error.rfind(dir / "no-such-folder/out.png: cannot write", 0), 0u) << error;
  // A full disk, simulated with a file-size limit: writes past 2000 bytes fail with EFBIG.
  {
    struct rlimit saved;
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
    const auto previous = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = saved;
    small.rlim_cur = 2000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    const std::string full = write_png(dir / "full.png", random_image(256, 256, 3, 8, 5).view());
    setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previous);
    EXPECT_NE(full.find("write failed"), std::string::npos) << full;
    EXPECT_FALSE(fs::exists(dir / "full.png"));
  }
  size_t leftovers = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) leftovers += entry.path().filename().string().find(".tmp-") != std::string::npos;
  EXPECT_EQ(leftovers, 0u);
  // Overwriting keeps the old file until the new one is complete, and leaves no temporary file.
  ASSERT_EQ(write_png(dir / "x.png", img.view()), "");
  ASSERT_EQ(write_png(dir / "x.png", random_image(4, 4, 1, 8, 4).view()), "");
  Image back;
  ASSERT_EQ(read_png(dir / "x.png", back), "");
  EXPECT_EQ(back.width, 4u);
  for (const auto& entry : fs::directory_iterator(dir.path)) EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos);
}

}  // namespace
}  // namespace wr::io
