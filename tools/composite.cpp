// `wrinkles composite`: bakes the wrinkled normal map of the animated-wrinkle half of the talk on the
// CPU: base + stretch and compress wrinkle maps, region masks and one signed weight per region; or a
// rig's K maps and regions at a time (--rig), or at every frame of a range (--frames).
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "interrupt.h"
#include "wrinkles/composite.h"
#include "wrinkles/io/atomic_file.h"
#include "character.h"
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
    "opengl); --bits defaults to the base's depth. The output is written atomically.\n"
    "\n"
    "usage: wrinkles composite --rig RIG.json (--time T --out OUT.png | --frames A:B [--fps F] --out DIR/)\n"
    "                          [--top-k K] [--bits 8|16] [--threads N] [--color-out C.png] [--occlusion-out O.png]\n"
    "Bakes a rig's maps (wrinkle_maps or its K maps), masks and regions with every region's weight\n"
    "source evaluated at T seconds (curves, constants, morph targets of its glTF at T, its capture take),\n"
    "with the rig's blend and green convention; --frames bakes frames A..B at --fps (default 24) into\n"
    "DIR/frame_NNNN.png. --top-k keeps the K regions of largest |weight| (default: the rig's top_k).\n"
    "--color-out and --occlusion-out (with --time) bake the rig's colour and occlusion layers with the\n"
    "same influences: base + sum_k i_k (variant_k - base), clamped (base_color / base_occlusion and each\n"
    "map's color / occlusion variant in the rig).\n";

// A bad command line exits 2, a bad input file 1; both print one line.
int fail(const std::string& message, int code = 1) { return report("composite", message, code); }
int bad_args(const std::string& message) { return fail(message, 2); }

struct CompositeOptions {
  std::string rig_path, base_path, stretch_path, compress_path, out_path, weights_text, color_out,
      occlusion_out;
  float time = 0, fps = 24;
  int frame_a = 0, frame_b = -1, top_k = -1;  // top_k -1: the rig's
  bool has_time = false, frames = false;
  std::vector<std::string> mask_paths;
  std::vector<float> weights;  // one signed weight per region
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  unsigned bits = 0, threads = 0;
};

// One option into `o`; -1 to go on, else the exit code.
int composite_option(const std::string& a, const char* v, CompositeOptions& o) {
  if (a == "--rig")
    o.rig_path = v;
  else if (a == "--color-out")
    o.color_out = v;
  else if (a == "--occlusion-out")
    o.occlusion_out = v;
  else if (a == "--time") {
    if (!number_option("composite", a, v, o.time, 0, kMaxTime)) return 2;
    o.has_time = true;
  } else if (a == "--fps") {
    if (!number_option("composite", a, v, o.fps, 0.001f, 10000)) return 2;
  } else if (a == "--frames") {
    if (!frames_option("composite", v, o.frame_a, o.frame_b)) return 2;
    o.frames = true;
  } else if (a == "--top-k") {
    float k;
    if (!parse_float(v, k) || k < 0 || k > 1e6f || k != float(int(k)))
      return bad_args("--top-k must be a whole number >= 0, got '" + std::string(v) + "'");
    o.top_k = int(k);
  } else if (a == "--base")
    o.base_path = v;
  else if (a == "--stretch")
    o.stretch_path = v;
  else if (a == "--compress")
    o.compress_path = v;
  else if (a == "--mask")
    o.mask_paths.push_back(v);
  else if (a == "--weights")
    o.weights_text = v;
  else if (a == "--out")
    o.out_path = v;
  else if (a == "--blend") {
    if (!enum_option("composite", a, v, o.blend)) return 2;
  } else if (a == "--green") {
    if (!enum_option("composite", a, v, o.green)) return 2;
  } else if (a == "--bits") {
    if (std::strcmp(v, "8") && std::strcmp(v, "16"))
      return bad_args("--bits must be 8 or 16, got '" + std::string(v) + "'");
    o.bits = unsigned(std::atoi(v));
  } else if (a == "--threads") {
    float t;
    if (!parse_float(v, t) || t < 1 || t > 256 || t != float(unsigned(t)))
      return bad_args("--threads must be a whole number in [1, 256]");
    o.threads = unsigned(t);
  } else {
    return bad_args("unknown option '" + a + "' (try --help)");
  }
  return -1;
}

// The command line into `o`, the weights checked against the masks; -1 to go on, else the exit code.
int parse_composite(int argc, char** argv, CompositeOptions& o) {
  CommandLine cl(composite_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [a, value] : cl.options())
    if (const int r = composite_option(a, value.c_str(), o); r >= 0) return r;
  if (!o.rig_path.empty()) {
    if (!o.base_path.empty() || !o.stretch_path.empty() || !o.compress_path.empty() ||
        !o.mask_paths.empty() || !o.weights_text.empty())
      return bad_args(
          "--rig takes its maps, masks and weights from the rig: give --rig or --base/--stretch/--compress/--mask/--weights");
    if (o.out_path.empty()) return bad_args("--out is required (OUT.png, or a folder with --frames)");
    if (o.frames == o.has_time)
      return bad_args(o.frames ? "give --time or --frames, not both"
                               : "--rig needs --time T or --frames A:B");
    while (o.out_path.size() > 1 && o.out_path.back() == '/') o.out_path.pop_back();
    if (o.frames && io::image_format(o.out_path) != io::ImageFormat::none)
      return bad_args("--frames writes one PNG per frame into a folder; --out " + o.out_path +
                      " names an image (give a folder, e.g. frames/)");
    if (!o.frames && io::image_format(o.out_path) != io::ImageFormat::png)
      return bad_args("--out " + o.out_path + ": the bake is a PNG (the name must end in .png)");
    if (o.frames && (!o.color_out.empty() || !o.occlusion_out.empty()))
      return bad_args("--color-out and --occlusion-out go with --time");
    for (const std::string* layer : {&o.color_out, &o.occlusion_out})
      if (!layer->empty() && io::image_format(*layer) != io::ImageFormat::png)
        return bad_args(*layer + ": a layer bake is a PNG (the name must end in .png)");
    return -1;
  }
  if (o.has_time || o.frames || o.top_k >= 0 || !o.color_out.empty() || !o.occlusion_out.empty())
    return bad_args("--time, --frames, --top-k, --color-out and --occlusion-out go with --rig");
  if (o.base_path.empty()) return bad_args("--base is required (try --help)");
  if (o.stretch_path.empty()) return bad_args("--stretch is required (try --help)");
  if (o.compress_path.empty()) return bad_args("--compress is required (try --help)");
  if (o.out_path.empty()) return bad_args("--out is required (try --help)");
  if (o.weights_text.empty()) return bad_args("--weights is required (try --help)");
  std::vector<float>& weights = o.weights;
  if (!parse_float_list(o.weights_text, weights))
    return bad_args("--weights must be numbers separated by commas, got '" + o.weights_text + "'");
  for (size_t r = 0; r < weights.size(); ++r)
    if (weights[r] < -1.0f || weights[r] > 1.0f)
      return bad_args("weight " + std::to_string(r) + " is " + std::to_string(weights[r]) +
                      ", outside [-1, 1]");
  if (o.mask_paths.empty() && weights.size() != 1)
    return bad_args("without --mask there is one region, so --weights takes 1 value, got " +
                    std::to_string(weights.size()));
  if (!o.mask_paths.empty() && (weights.size() + 3) / 4 != o.mask_paths.size())
    return bad_args(std::to_string(o.mask_paths.size()) + " mask(s) hold " +
                    std::to_string(4 * o.mask_paths.size() - 3) + " to " +
                    std::to_string(4 * o.mask_paths.size()) + " regions (4 a texture), but --weights gave " +
                    std::to_string(weights.size()));
  return -1;
}

struct CompositeInputs {
  io::Image base, stretch, compress;
  std::vector<io::Image> masks;
};

// Every input loaded and checked before anything is written; -1 to go on, else the exit code.
int load_inputs(const CompositeOptions& o, CompositeInputs& in) {
  in.masks.resize(o.mask_paths.size());
  for (auto [path, image] : {std::pair{&o.base_path, &in.base},
                             {&o.stretch_path, &in.stretch},
                             {&o.compress_path, &in.compress}}) {
    if (Status error = io::read_image(*path, *image); !error) return fail(error.message);
    if (image->channels < 2) return fail(*path + ": a normal map needs 2, 3 or 4 channels, this one has 1");
  }
  for (size_t m = 0; m < in.masks.size(); ++m)
    if (Status error = io::read_image(o.mask_paths[m], in.masks[m]); !error) return fail(error.message);
  for (size_t r = 0; r < o.weights.size(); ++r)
    if (in.masks.size() && in.masks[r / 4].channels <= r % 4)
      return fail(o.mask_paths[r / 4] + ": region " + std::to_string(r) + " needs channel " + "rgba"[r % 4] +
                  ", but the mask has " + std::to_string(in.masks[r / 4].channels) + " channel(s)");
  return -1;
}

// A rig's inputs: the character (its glTF for morph-driven weights, its take, its base, and every
// map, mask and layer of the rig decoded by load_character), and what its bakes read.
struct RigInputs {
  io::Character character;
  io::RigBake bake;
};

// -1 to go on, else the exit code.
int load_rig_inputs(const CompositeOptions& o, RigInputs& in) {
  std::vector<std::string> warnings;
  if (Status e = io::load_character(o.rig_path, in.character, warnings); !e) return fail(e.message);
  const io::Character& c = in.character;
  if (!c.has_rig) return fail(o.rig_path + ": --rig takes a rig file (.json)");
  if (Status e = io::prepare_bake(c, in.bake); !e) return fail(e.message);
  if (!o.color_out.empty() && c.base_color.pixels.empty())
    return fail(o.rig_path + ": --color-out needs base_color in the rig");
  if (!o.occlusion_out.empty() && c.base_occlusion.pixels.empty())
    return fail(o.rig_path + ": --occlusion-out needs base_occlusion in the rig");
  return -1;
}

// A colour or occlusion layer with the normal bake's influences, to `path`; -1 to go on, else the
// exit code.
int bake_layer(const CompositeOptions& o, const io::Image& base, const std::vector<io::Image>& layer_variants,
               std::span<const ImageView> masks, std::span<const float> map_weights, const std::string& path,
               ThreadPool& pool) {
  std::vector<ImageView> variants;
  for (const io::Image& v : layer_variants) variants.push_back(v.pixels.empty() ? ImageView{} : v.view());
  const LayerDesc desc{base.view(), variants, masks, map_weights};
  io::Image out;
  out.width = base.width;
  out.height = base.height;
  out.channels = base.channels;
  out.bits = base.bits;
  out.pixels.resize(size_t(out.width) * out.height * out.channels * out.bits / 8);
  const OutputImage target{out.pixels.data(), out.width, out.height, out.channels, out.bits, 0};
  if (Status s = validate_layer(desc, target); !s) return fail(o.rig_path + ": " + path + ": " + s.message);
  composite_layer(target, desc, &pool);
  if (Status error = io::write_png(path, out.view()); !error) return fail(error.message);
  return -1;
}

// The rig's bake at `time` into `path`; -1 to go on, else the exit code.
int bake_rig_at(const CompositeOptions& o, const RigInputs& in, float time, const std::string& path,
                ThreadPool& pool) {
  const io::Character& c = in.character;
  io::Image out;
  std::vector<float> map_weights;
  if (Status s = io::bake_rig(c, in.bake, time, out, o.top_k, o.bits, &pool, &map_weights); !s)
    return fail(s.message);
  if (Status error = io::write_png(path, out.view()); !error) return fail(error.message);
  std::vector<ImageView> masks;
  for (const io::Image& m : in.bake.masks) masks.push_back(m.view());
  if (!o.color_out.empty())
    if (const int r = bake_layer(o, c.base_color, c.color_variants, masks, map_weights, o.color_out, pool);
        r >= 0)
      return r;
  if (!o.occlusion_out.empty())
    if (const int r =
            bake_layer(o, c.base_occlusion, c.occlusion_variants, masks, map_weights, o.occlusion_out, pool);
        r >= 0)
      return r;
  return -1;
}

int composite_rig(const CompositeOptions& o) {
  RigInputs in;
  if (const int r = load_rig_inputs(o, in); r >= 0) return r;
  ThreadPool pool(o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency()));
  if (!o.frames) {
    if (const int r = bake_rig_at(o, in, o.time, o.out_path, pool); r >= 0) return r;
    std::string layers;  // the colour and occlusion bakes beside it
    for (const std::string* layer : {&o.color_out, &o.occlusion_out})
      if (!layer->empty()) layers += " and " + *layer;
    std::printf("wrinkles composite: wrote %s%s (%ux%u, %zu maps, %zu regions at %g s, blend %s)\n",
                o.out_path.c_str(), layers.c_str(), in.bake.base->width, in.bake.base->height,
                in.character.maps.size(), in.character.rig.regions.size(), double(o.time),
                to_string(in.character.rig.blend));
    return 0;
  }
  struct stat st;
  if (stat(o.out_path.c_str(), &st) != 0 && mkdir(o.out_path.c_str(), 0777) != 0)
    return fail(o.out_path + ": cannot create the folder (" + std::strerror(errno) + ")");
  if (stat(o.out_path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    return fail(o.out_path + ": not a folder (--frames writes one PNG per frame into it)");
  io::remove_stale_temporaries(o.out_path);  // a killed earlier run's partial frames
  for (int f = o.frame_a; f <= o.frame_b; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04d.png", f);
    if (const int r = bake_rig_at(o, in, float(f) / o.fps, o.out_path + name, pool); r >= 0) return r;
    if (stop_requested()) {
      std::fprintf(
          stderr,
          "wrinkles composite: interrupted after %d of %d frames; the frames written (%s/frame_%04d.png .. frame_%04d.png) are complete\n",
          f - o.frame_a + 1, o.frame_b - o.frame_a + 1, o.out_path.c_str(), o.frame_a, f);
      return 130;
    }
  }
  std::printf("wrinkles composite: wrote %d frames to %s/ (%ux%u, %zu maps, %zu regions, %g fps)\n",
              o.frame_b - o.frame_a + 1, o.out_path.c_str(), in.bake.base->width, in.bake.base->height,
              in.character.maps.size(), in.character.rig.regions.size(), double(o.fps));
  return 0;
}

}  // namespace

const CommandSpec& composite_command() {
  static const CommandSpec spec{
      "composite",
      "bake a wrinkled normal map: base + stretch/compress maps, masks, weights (or a rig)",
      kUsage,
      {"--base", "--stretch", "--compress", "--mask", "--weights", "--out", "--blend", "--green", "--bits",
       "--threads", "--rig", "--time", "--frames", "--fps", "--top-k", "--color-out", "--occlusion-out"},
      {},
      false};
  return spec;
}

int composite(int argc, char** argv) {
  CompositeOptions o;
  if (const int r = parse_composite(argc, argv, o); r >= 0) return r;
  if (o.frames) poll_stop_requests();  // a sequence stops cleanly between frames
  if (!o.rig_path.empty()) return composite_rig(o);
  CompositeInputs in;
  if (const int r = load_inputs(o, in); r >= 0) return r;

  std::vector<float> map_weights(2 * o.weights.size());
  for (size_t r = 0; r < o.weights.size(); ++r)
    signed_weight_to_map_weights(o.weights[r], &map_weights[2 * r]);
  const ImageView maps[2] = {in.stretch.view(), in.compress.view()};  // kStretchMap, kCompressMap
  std::vector<ImageView> mask_views;
  for (const io::Image& m : in.masks) mask_views.push_back(m.view());
  CompositeDesc desc{in.base.view(), maps, mask_views, map_weights, o.blend, o.green, o.green};

  io::Image out;
  out.width = in.base.width;
  out.height = in.base.height;
  out.channels = in.base.channels == 4 ? 4 : 3;
  out.bits = o.bits ? o.bits : in.base.bits;
  out.pixels.resize(size_t(out.width) * out.height * out.channels * out.bits / 8);
  const OutputImage target{out.pixels.data(), out.width, out.height, out.channels, out.bits, 0};
  if (Status s = validate(desc, target); !s) return fail(s.message);

  ThreadPool pool(o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency()));
  wr::composite(target, desc, &pool);
  if (Status error = io::write_png(o.out_path, out.view()); !error) return fail(error.message);
  std::printf("wrinkles composite: wrote %s (%ux%u, %u channels, %u-bit, %zu region(s), blend %s)\n",
              o.out_path.c_str(), out.width, out.height, out.channels, out.bits, o.weights.size(),
              to_string(o.blend));
  return 0;
}

}  // namespace wr::tools
