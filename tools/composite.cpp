// `wrinkles composite`: bakes the wrinkled normal map of the animated-wrinkle half of the talk on the
// CPU: base + stretch and compress wrinkle maps, region masks and one signed weight per region.
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "wrinkles/composite.h"
#include "wrinkles/io/image.h"
#include "wrinkles/masks.h"

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles composite --base B.png --stretch S.png --compress C.png [--mask M.png]...\n"
    "                          --weights s0,s1,... [--blend whiteout|rnm|udn|partial-derivative|linear]\n"
    "                          [--green opengl|directx] [--bits 8|16] [--threads N] --out OUT.png\n"
    "Bakes the wrinkled normal map n = blend(base, wrinkle). One signed weight per region, in mask order\n"
    "(region i is mask i/4, channel i%4 = r, g, b, a): s > 0 blends in the compress map, s < 0 the stretch\n"
    "map, 0 leaves the base. Without --mask, one weight applies everywhere. Maps of other sizes than the\n"
    "base are sampled bilinearly. --green names the convention of all the maps, in and out (default\n"
    "opengl); --bits defaults to the base's depth. The output is written atomically.\n";

// A bad command line exits 2, a bad input file 1; both print one line.
int fail(const std::string& message, int code = 1) { return report("composite", message, code); }
int bad_args(const std::string& message) { return fail(message, 2); }

}  // namespace

int composite(int argc, char** argv) {
  std::string base_path, stretch_path, compress_path, out_path, weights_text;
  std::vector<std::string> mask_paths;
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  unsigned bits = 0, threads = 0;
  CommandLine cl("composite", kUsage,
                 {"--base", "--stretch", "--compress", "--mask", "--weights", "--out", "--blend", "--green", "--bits", "--threads"}, {},
                 false);
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [a, value] : cl.options()) {
    const char* v = value.c_str();
    if (a == "--base") base_path = v;
    else if (a == "--stretch") stretch_path = v;
    else if (a == "--compress") compress_path = v;
    else if (a == "--mask") mask_paths.push_back(v);
    else if (a == "--weights") weights_text = v;
    else if (a == "--out") out_path = v;
    else if (a == "--blend") {
      if (!enum_option("composite", a, v, blend)) return 2;
    } else if (a == "--green") {
      if (!enum_option("composite", a, v, green)) return 2;
    } else if (a == "--bits") {
      if (std::strcmp(v, "8") && std::strcmp(v, "16")) return bad_args("--bits must be 8 or 16, got '" + std::string(v) + "'");
      bits = unsigned(std::atoi(v));
    } else if (a == "--threads") {
      float t;
      if (!parse_float(v, t) || t < 1 || t > 256 || t != float(unsigned(t))) return bad_args("--threads must be a whole number in [1, 256]");
      threads = unsigned(t);
    } else {
      return bad_args("unknown option '" + a + "' (try --help)");
    }
  }
  if (base_path.empty()) return bad_args("--base is required (try --help)");
  if (stretch_path.empty()) return bad_args("--stretch is required (try --help)");
  if (compress_path.empty()) return bad_args("--compress is required (try --help)");
  if (out_path.empty()) return bad_args("--out is required (try --help)");
  if (weights_text.empty()) return bad_args("--weights is required (try --help)");

  std::vector<float> weights;
  if (!parse_float_list(weights_text, weights)) return bad_args("--weights must be numbers separated by commas, got '" + weights_text + "'");
  for (size_t r = 0; r < weights.size(); ++r)
    if (weights[r] < -1.0f || weights[r] > 1.0f)
      return bad_args("weight " + std::to_string(r) + " is " + std::to_string(weights[r]) + ", outside [-1, 1]");
  if (mask_paths.empty() && weights.size() != 1)
    return bad_args("without --mask there is one region, so --weights takes 1 value, got " + std::to_string(weights.size()));
  if (!mask_paths.empty() && (weights.size() + 3) / 4 != mask_paths.size())
    return bad_args(std::to_string(mask_paths.size()) + " mask(s) hold " + std::to_string(4 * mask_paths.size() - 3) + " to " +
                std::to_string(4 * mask_paths.size()) + " regions (4 a texture), but --weights gave " + std::to_string(weights.size()));

  // Load and check every input before writing anything.
  io::Image base, stretch, compress;
  std::vector<io::Image> masks(mask_paths.size());
  for (auto [path, image] : {std::pair{&base_path, &base}, {&stretch_path, &stretch}, {&compress_path, &compress}}) {
    const std::string error = io::read_image(*path, *image).message;
    if (!error.empty()) return fail(error);
    if (image->channels < 2) return fail(*path + ": a normal map needs 2, 3 or 4 channels, this one has 1");
  }
  for (size_t m = 0; m < masks.size(); ++m) {
    const std::string error = io::read_image(mask_paths[m], masks[m]).message;
    if (!error.empty()) return fail(error);
  }
  for (size_t r = 0; r < weights.size(); ++r)
    if (masks.size() && masks[r / 4].channels <= r % 4)
      return fail(mask_paths[r / 4] + ": region " + std::to_string(r) + " needs channel " + "rgba"[r % 4] + ", but the mask has " +
                  std::to_string(masks[r / 4].channels) + " channel(s)");

  std::vector<float> map_weights(2 * weights.size());
  for (size_t r = 0; r < weights.size(); ++r) signed_weight_to_map_weights(weights[r], &map_weights[2 * r]);
  const ImageView maps[2] = {stretch.view(), compress.view()};  // kStretchMap, kCompressMap
  std::vector<ImageView> mask_views;
  for (const io::Image& m : masks) mask_views.push_back(m.view());
  CompositeDesc desc{base.view(), maps, mask_views, map_weights, blend, green, green};

  io::Image out;
  out.width = base.width, out.height = base.height;
  out.channels = base.channels == 4 ? 4 : 3;
  out.bits = bits ? bits : base.bits;
  out.pixels.resize(size_t(out.width) * out.height * out.channels * out.bits / 8);
  const OutputImage target{out.pixels.data(), out.width, out.height, out.channels, out.bits, 0};
  if (Status s = validate(desc, target); !s) return fail(s.message);

  ThreadPool pool(threads ? threads : std::max(1u, std::thread::hardware_concurrency()));
  wr::composite(target, desc, &pool);
  const std::string error = io::write_png(out_path, out.view()).message;
  if (!error.empty()) return fail(error);
  std::printf("wrinkles composite: wrote %s (%ux%u, %u channels, %u-bit, %zu region(s), blend %s)\n", out_path.c_str(),
              out.width, out.height, out.channels, out.bits, weights.size(), to_string(blend));
  return 0;
}

}  // namespace wr::tools
