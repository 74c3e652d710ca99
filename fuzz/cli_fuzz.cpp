// libFuzzer target for the command-line tool's file readers and its numbers: `inspect`, `weights`,
// `composite` and `rig init` run in-process on a fuzzed file with a fuzzed command line. Any input
// ends in an exit code of 0, 1 or 2, never a crash, a hang or an exception out of the command.
//
// An input is one line of arguments (the command first, separated by spaces) and then a file's bytes.
// "@.EXT" in the arguments names that file, written as in.EXT into a scratch folder that is the working
// folder of the run. The folder also holds real inputs, rewritten before every run: sleeve.glb (a
// Blender export), 16x16 PNG maps (base.png, stretch.png, compress.png, mask.png) and a capture take
// (take.csv); a fuzzed rig can name them. No argument reaches outside the folder: a '/' in one is
// dropped and ".." becomes "_.", and --device is always cpu (the GPU paths are the GL and Vulkan
// tests' business).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "commands.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/png.h"

namespace {

namespace fs = std::filesystem;

struct Fixture {
  std::string name;
  std::vector<uint8_t> bytes;
};

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A 16x16 RGB(A) PNG of one colour, as bytes.
std::vector<uint8_t> flat_png(const fs::path& folder, const char* name, std::vector<uint8_t> texel) {
  wr::io::Image image{16, 16, uint32_t(texel.size()), 8, {}};
  for (int i = 0; i < 16 * 16; ++i) image.pixels.insert(image.pixels.end(), texel.begin(), texel.end());
  const std::string path = (folder / name).string();
  if (!wr::io::write_png(path, image.view())) std::abort();
  return file_bytes(path);
}

struct Scratch {
  fs::path folder;
  std::vector<Fixture> fixtures;
};

Scratch& scratch() {
  static Scratch s = [] {
    Scratch made;
    char pattern[] = "/tmp/wrinkles-cli-fuzz-XXXXXX";
    if (!mkdtemp(pattern)) std::abort();
    made.folder = pattern;
    made.fixtures = {
        {"sleeve.glb", file_bytes(WRINKLES_SOURCE_DIR "/assets/blender/sleeve.glb")},
        {"base.png", flat_png(made.folder, "base.png", {128, 128, 255})},
        {"stretch.png", flat_png(made.folder, "stretch.png", {160, 128, 230})},
        {"compress.png", flat_png(made.folder, "compress.png", {96, 140, 230})},
        {"mask.png", flat_png(made.folder, "mask.png", {255, 0, 128, 0})},
        {"take.csv", {}},
    };
    const std::string take =
        "Timecode,BlendShapeCount,browInnerUp,jawOpen\n00:00:00:00.000,2,0.5,0\n00:00:00:10.000,2,1,0.25\n";
    made.fixtures.back().bytes.assign(take.begin(), take.end());
    if (made.fixtures[0].bytes.empty()) std::abort();  // the Blender file must be there
    if (chdir(made.folder.c_str()) != 0) std::abort();
    std::atexit([] { fs::remove_all(scratch().folder); });
    return made;
  }();
  return s;
}

// Empties the scratch folder and writes the fixtures and the fuzzed file into it.
void reset(const Scratch& s, const std::string& input_name, const uint8_t* data, size_t size) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(s.folder, ec)) fs::remove_all(entry.path(), ec);
  for (const Fixture& f : s.fixtures)
    std::ofstream(s.folder / f.name, std::ios::binary)
        .write(reinterpret_cast<const char*>(f.bytes.data()), std::streamsize(f.bytes.size()));
  if (!input_name.empty())
    std::ofstream(s.folder / input_name, std::ios::binary)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Scratch& s = scratch();
  size_t line_end = 0;
  while (line_end < size && data[line_end] != '\n') ++line_end;
  if (line_end > 512) return 0;  // a command line, not a file
  std::vector<std::string> args;
  std::string input_name;
  for (size_t i = 0; i < line_end;) {
    size_t j = i;
    while (j < line_end && data[j] != ' ') ++j;
    std::string token(reinterpret_cast<const char*>(data) + i, j - i);
    i = j + 1;
    if (token.empty()) continue;
    std::erase(token, '/');
    std::erase(token, '\0');
    for (size_t dots = token.find(".."); dots != std::string::npos; dots = token.find(".."))
      token[dots] = '_';  // not the parent
    if (token.rfind("@.", 0) == 0 && token.size() <= 8) token = input_name = "in" + token.substr(1);
    if (!args.empty() && args.back() == "--device") token = "cpu";
    args.push_back(token);
  }
  if (args.empty()) return 0;
  const size_t body = line_end < size ? line_end + 1 : size;
  reset(s, input_name, data + body, size - body);

  std::vector<char*> argv;
  for (size_t i = 1; i < args.size(); ++i) argv.push_back(args[i].data());
  argv.push_back(nullptr);
  const int argc = int(args.size()) - 1;
  const std::string& command = args[0];
  int code = 0;
  if (command == "inspect")
    code = wr::tools::inspect(argc, argv.data());
  else if (command == "weights")
    code = wr::tools::weights(argc, argv.data());
  else if (command == "composite")
    code = wr::tools::composite(argc, argv.data());
  else if (command == "rig")
    code = wr::tools::rig(argc, argv.data());
  else
    return 0;
  if (code < 0 || code > 2) std::abort();  // 0 done, 1 bad input, 2 bad usage
  return 0;
}
