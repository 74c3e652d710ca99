// AtomicFile (io/atomic_file.h) replaces regular files only: symlinks write their target, devices and
// FIFOs are written in place, folders are refused.
#include "wrinkles/io/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "../temp_folder.h"

namespace wr::io {
namespace {

using test::TempFolder;
namespace fs = std::filesystem;

std::string write(const std::string& path, const std::string& text) {
  AtomicFile out(path);
  if (!out.ok()) return out.error().message;
  std::fwrite(text.data(), 1, text.size(), out.file());
  return out.commit().message;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(AtomicFile, RegularFileIsReplacedWhole) {
  TempFolder dir;
  ASSERT_EQ(write(dir / "a.txt", "old"), "");
  ASSERT_EQ(write(dir / "a.txt", "new"), "");
  EXPECT_EQ(read(dir / "a.txt"), "new");
  EXPECT_EQ(dir.temporaries(), 0u);
}

TEST(AtomicFile, SymlinkWritesItsTargetAndStaysALink) {
  TempFolder dir;
  fs::create_directory(dir.path / "real");
  ASSERT_EQ(write(dir / "real/out.csv", "old"), "");
  fs::create_symlink("real/out.csv", dir.path / "link.csv");  // relative, as `ln -s` makes them
  ASSERT_EQ(write(dir / "link.csv", "new"), "");
  EXPECT_TRUE(fs::is_symlink(dir.path / "link.csv"));
  EXPECT_EQ(read(dir / "real/out.csv"), "new");
  EXPECT_EQ(dir.temporaries(), 0u);
  size_t beside = 0;
  for (const auto& e : fs::directory_iterator(dir.path / "real"))
    beside += e.path().filename().string().find(".tmp-") != std::string::npos;
  EXPECT_EQ(beside, 0u);
  // A dangling link creates the file it names; a loop is an error.
  fs::create_symlink("real/new.csv", dir.path / "dangling.csv");
  ASSERT_EQ(write(dir / "dangling.csv", "made"), "");
  EXPECT_EQ(read(dir / "real/new.csv"), "made");
  fs::create_symlink("loop2", dir.path / "loop1");
  fs::create_symlink("loop1", dir.path / "loop2");
  EXPECT_EQ(write(dir / "loop1", "x"), dir / "loop1" + ": cannot write (a loop of symbolic links)");
}

TEST(AtomicFile, DevicesAreWrittenInPlace) {
  struct stat st;
  ASSERT_EQ(write("/dev/null", std::string(100000, 'x')), "");
  ASSERT_EQ(stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null must stay a device";
  // /dev/full refuses every write: the error comes back, and the device is left alone.
  const std::string full = write("/dev/full", std::string(100000, 'x'));
  EXPECT_EQ(full.rfind("/dev/full: write failed (", 0), 0u) << full;
  ASSERT_EQ(stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST(AtomicFile, FifoIsWrittenInPlace) {
  TempFolder dir;
  const std::string fifo = dir / "pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = read(fifo); });
  EXPECT_EQ(write(fifo, "through the pipe"), "");
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  struct stat st;
  ASSERT_EQ(stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(AtomicFile, FolderIsAnError) {
  TempFolder dir;
  EXPECT_EQ(write(dir.path.string(), "x"), dir.path.string() + ": is a folder, not a file");
}

}  // namespace
}  // namespace wr::io
