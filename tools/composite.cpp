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

struct CompositeOptions {
  std::string base_path, stretch_path, compress_path, out_path, weights_text;
  std::vector<std::string> mask_paths;
  std::vector<float> weights;  // one signed weight per region
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  unsigned bits = 0, threads = 0;
};

// One option into `o`; -1 to go on, else the exit code.
int composite_option(const std::string& a, const char* v, CompositeOptions& o) {
  if (a == "--base") o.base_path = v;
  else if (a == "--stretch") o.stretch_path = v;
  else if (a == "--compress") o.compress_path = v;
  else if (a == "--mask") o.mask_paths.push_back(v);
  else if (a == "--weights") o.weights_text = v;
  else if (a == "--out") o.out_path = v;
  else if (a == "--blend") {
    if (!enum_option("composite", a, v, o.blend)) return 2;
  } else if (a == "--green") {
    if (!enum_option("composite", a, v, o.green)) return 2;
  } else if (a == "--bits") {
    if (std::strcmp(v, "8") && std::strcmp(v, "16")) return bad_args("--bits must be 8 or 16, got '" + std::string(v) + "'");
    o.bits = unsigned(std::atoi(v));
  } else if (a == "--threads") {
    float t;
    if (!parse_float(v, t) || t < 1 || t > 256 || t != float(unsigned(t))) return bad_args("--threads must be a whole number in [1, 256]");
    o.threads = unsigned(t);
  } else {
    return bad_args("unknown option '" + a + "' (try --help)");
  }
  return -1;
}

// The command line into `o`, the weights checked against the masks; -1 to go on, else the exit code.
int parse_composite(int argc, char** argv, CompositeOptions& o) {
  CommandLine cl("composite", kUsage,
                 {"--base", "--stretch", "--compress", "--mask", "--weights", "--out", "--blend", "--green", "--bits", "--threads"}, {},
                 false);
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [a, value] : cl.options())
    if (const int r = composite_option(a, value.c_str(), o); r >= 0) return r;
  if (o.base_path.empty()) return bad_args("--base is required (try --help)");
  if (o.stretch_path.empty()) return bad_args("--stretch is required (try --help)");
  if (o.compress_path.empty()) return bad_args("--compress is required (try --help)");
  if (o.out_path.empty()) return bad_args("--out is required (try --help)");
  if (o.weights_text.empty()) return bad_args("--weights is required (try --help)");
  std::vector<float>& weights = o.weights;
  if (!parse_float_list(o.weights_text, weights)) return bad_args("--weights must be numbers separated by commas, got '" + o.weights_text + "'");
  for (size_t r = 0; r < weights.size(); ++r)
    if (weights[r] < -1.0f || weights[r] > 1.0f)
      return bad_args("weight " + std::to_string(r) + " is " + std::to_string(weights[r]) + ", outside [-1, 1]");
  if (o.mask_paths.empty() && weights.size() != 1)
    return bad_args("without --mask there is one region, so --weights takes 1 value, got " + std::to_string(weights.size()));
  if (!o.mask_paths.empty() && (weights.size() + 3) / 4 != o.mask_paths.size())
    return bad_args(std::to_string(o.mask_paths.size()) + " mask(s) hold " + std::to_string(4 * o.mask_paths.size() - 3) + " to " +
                    std::to_string(4 * o.mask_paths.size()) + " regions (4 a texture), but --weights gave " + std::to_string(weights.size()));
  return -1;
}

struct CompositeInputs {
  io::Image base, stretch, compress;
  std::vector<io::Image> masks;
};

// Every input loaded and checked before anything is written; -1 to go on, else the exit code.
int load_inputs(const CompositeOptions& o, CompositeInputs& in) {
  in.masks.resize(o.mask_paths.size());
  for (auto [path, image] : {std::pair{&o.base_path, &in.base}, {&o.stretch_path, &in.stretch}, {&o.compress_path, &in.compress}}) {
    if (Status error = io::read_image(*path, *image); !error) return fail(error.message);
    if (image->channels < 2) return fail(*path + ": a normal map needs 2, 3 or 4 channels, this one has 1");
  }
  for (size_t m = 0; m < in.masks.size(); ++m)
    if (Status error = io::read_image(o.mask_paths[m], in.masks[m]); !error) return fail(error.message);
  for (size_t r = 0; r < o.weights.size(); ++r)
    if (in.masks.size() && in.masks[r / 4].channels <= r % 4)
      return fail(o.mask_paths[r / 4] + ": region " + std::to_string(r) + " needs channel " + "rgba"[r % 4] + ", but the mask has " +
                  std::to_string(in.masks[r / 4].channels) + " channel(s)");
  return -1;
}

}  // namespace

int composite(int argc, char** argv) {
  CompositeOptions o;
  if (const int r = parse_composite(argc, argv, o); r >= 0) return r;
  CompositeInputs in;
  if (const int r = load_inputs(o, in); r >= 0) return r;

  std::vector<float> map_weights(2 * o.weights.size());
  for (size_t r = 0; r < o.weights.size(); ++r) signed_weight_to_map_weights(o.weights[r], &map_weights[2 * r]);
  const ImageView maps[2] = {in.stretch.view(), in.compress.view()};  // kStretchMap, kCompressMap
  std::vector<ImageView> mask_views;
  for (const io::Image& m : in.masks) mask_views.push_back(m.view());
  CompositeDesc desc{in.base.view(), maps, mask_views, map_weights, o.blend, o.green, o.green};

  io::Image out;
  out.width = in.base.width, out.height = in.base.height;
  out.channels = in.base.channels == 4 ? 4 : 3;
  out.bits = o.bits ? o.bits : in.base.bits;
  out.pixels.resize(size_t(out.width) * out.height * out.channels * out.bits / 8);
  const OutputImage target{out.pixels.data(), out.width, out.height, out.channels, out.bits, 0};
  if (Status s = validate(desc, target); !s) return fail(s.message);

  ThreadPool pool(o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency()));
  wr::composite(target, desc, &pool);
  if (Status error = io::write_png(o.out_path, out.view()); !error) return fail(error.message);
  std::printf("wrinkles composite: wrote %s (%ux%u, %u channels, %u-bit, %zu region(s), blend %s)\n", o.out_path.c_str(),
              out.width, out.height, out.channels, out.bits, o.weights.size(), to_string(o.blend));
  return 0;
}

}  // namespace wr::tools
