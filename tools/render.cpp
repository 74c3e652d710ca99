// `wrinkles render`: shaded (or debug) images of a character with animated and dynamic wrinkles, on the
// GPU (headless EGL: llvmpipe or a real GPU), one PNG per frame, each written atomically.
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "heat_map.h"
#include "interrupt.h"
#include "wrinkles/gl/character_gpu.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/character.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/png.h"

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles render FILE.glb|FILE.gltf|RIG.json --out OUT.png|DIR\n"
    "                       [--animation NAME|INDEX] [--time T | --frames A:B [--fps F]] [--size WxH]\n"
    "                       [--path geometry|compute|texture] [--view shaded|weights|masks|seams|normals|influence]\n"
    "                       [--smoothing angle|uniform|none|vertex-index] [--no-animated] [--no-dynamic]\n"
    "                       [--gain-stretch G] [--gain-compress G] [--blend MODE] [--yaw DEG] [--pitch DEG]\n"
    "                       [--samples N] [--texture-size N] [--blur-radius TEXELS] [--node NAME|INDEX]...\n"
    "                       [--no-legend]\n"
    "Renders the character on the GPU. --time writes one image to OUT.png (or OUT.jpg); --frames A:B writes frames A..B\n"
    "(time = frame / fps, default fps 24) to DIR/frame_NNNN.png. A rig file brings the wrinkle maps,\n"
    "masks and region weights; a glTF alone shows its normal texture and the dynamic weights (use\n"
    "--view weights). Defaults: the first animation, time 0, 960x540, the compute path, the rig's\n"
    "smoothing (angle), yaw 35, pitch 10, 4x multisampling, every mesh node of the scene (deformed ones\n"
    "with dynamic wrinkles, static ones unwrinkled); --node (repeatable) draws only the nodes named.\n"
    "--view weights shows the signed weight as ColorBrewer's RdBu (blue stretch, white 0, red compress)\n"
    "with a legend bar in the bottom-left corner (--no-legend: none).\n";

int fail(const std::string& message, int code = 1) { return report("render", message, code); }

}  // namespace

int render(int argc, char** argv) {
  std::string file, out, animation_name;
  std::vector<std::string> nodes;
  float time = 0, fps = 24, yaw = 35, pitch = 10, gain_stretch = -1, gain_compress = -1, blur_radius = 4;
  int frame_a = 0, frame_b = -1;
  bool frames = false, has_time = false, animated = true, dynamic = true, smoothing_given = false, blend_given = false;
  bool legend = true;
  uint32_t width = 960, height = 540, samples = 4, texture_size = 256;
  gl::WeightPath path = gl::WeightPath::compute;
  gl::View view = gl::View::shaded;
  Smoothing smoothing = Smoothing::angle;
  Blend blend = Blend::whiteout;
  CommandLine cl("render", kUsage,
                 {"--out", "--node", "--animation", "--time", "--fps", "--frames", "--size", "--path", "--view", "--smoothing",
                  "--blend", "--gain-stretch", "--gain-compress", "--yaw", "--pitch", "--samples", "--texture-size", "--blur-radius"},
                 {"--no-animated", "--no-dynamic", "--no-legend"}, true);
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  file = cl.file();
  for (const auto& [a, value] : cl.options()) {
    const char* v = value.c_str();
    if (a == "--no-animated") { animated = false; continue; }
    if (a == "--no-dynamic") { dynamic = false; continue; }
    if (a == "--no-legend") { legend = false; continue; }
    auto number = [&](float& dst, float lo, float hi) { return number_option("render", a, v, dst, lo, hi); };
    auto whole = [&](uint32_t& dst, float lo, float hi) {
      float f;
      if (!parse_float(v, f) || f < lo || f > hi || f != std::floor(f))
        return fail(a + " must be a whole number in [" + std::to_string(int(lo)) + ", " + std::to_string(int(hi)) + "], got '" + v + "'", 2), false;
      dst = uint32_t(f);
      return true;
    };
    if (a == "--out") out = v;
    else if (a == "--node") nodes.push_back(v);
    else if (a == "--animation") animation_name = v;
    else if (a == "--time") { if (!number(time, 0, kMaxTime)) return 2; has_time = true; }
    else if (a == "--fps") { if (!number(fps, 0.001f, 10000)) return 2; }
    else if (a == "--frames") {
      char tail = 0;
      if (std::sscanf(v, "%d:%d%c", &frame_a, &frame_b, &tail) != 2 || frame_a < 0 || frame_b < frame_a || frame_b - frame_a > 100000)
        return fail("--frames must be A:B with 0 <= A <= B, got '" + std::string(v) + "'", 2);
      frames = true;
    } else if (a == "--size") {
      if (!size_option("render", v, width, height)) return 2;
    } else if (a == "--path") {
      if (!enum_option("render", a, v, path)) return 2;
    } else if (a == "--view") {
      if (!enum_option("render", a, v, view)) return 2;
    } else if (a == "--smoothing") {
      if (!enum_option("render", a, v, smoothing)) return 2;
      smoothing_given = true;
    } else if (a == "--blend") {
      if (!enum_option("render", a, v, blend)) return 2;
      blend_given = true;
    } else if (a == "--gain-stretch") { if (!number(gain_stretch, 0, 100)) return 2; }
    else if (a == "--gain-compress") { if (!number(gain_compress, 0, 100)) return 2; }
    else if (a == "--yaw") { if (!number(yaw, -360, 360)) return 2; }
    else if (a == "--pitch") { if (!number(pitch, -89, 89)) return 2; }
    else if (a == "--samples") { if (!whole(samples, 1, 16)) return 2; }
    else if (a == "--texture-size") { if (!whole(texture_size, 8, 4096)) return 2; }
    else if (a == "--blur-radius") { if (!number(blur_radius, 0, 256)) return 2; }
    else return fail("unknown option '" + a + "' (try --help)", 2);
  }
  if (file.empty()) return fail("no input file (try --help)", 2);
  if (out.empty()) return fail("--out is required (OUT.png, or a folder with --frames)", 2);
  if (frames && has_time) return fail("give --time or --frames, not both", 2);
  while (out.size() > 1 && out.back() == '/') out.pop_back();
  if (frames && io::image_format(out) != io::ImageFormat::none)
    return fail("--frames writes one PNG per frame into a folder; --out " + out + " names an image (give a folder, e.g. frames/)", 2);
  if (!frames && io::image_format(out) == io::ImageFormat::none) return fail("--out " + out + ": the name must end in .png, .jpg or .jpeg (the format is chosen by it)", 2);

  io::Character character;
  std::vector<std::string> warnings;
  if (Status error = io::load_character(file, character, warnings, nodes); !error) return fail(error.message);
  for (const std::string& w : warnings) std::fprintf(stderr, "wrinkles render: warning: %s\n", w.c_str());
  int animation = character.scene.animations.empty() ? -1 : 0;
  if (!animation_name.empty()) {
    animation = find_animation(character.scene, animation_name);
    if (animation < 0)
      return fail(file + ": no animation named or numbered '" + animation_name + "' (" + std::to_string(character.scene.animations.size()) + " animations)");
  }
  if (!smoothing_given) smoothing = character.smoothing;
  if (blend_given) character.blend = blend;
  if (gain_stretch >= 0) character.gain_stretch = gain_stretch;
  if (gain_compress >= 0) character.gain_compress = gain_compress;

  if (frames) {
    struct stat st;
    if (stat(out.c_str(), &st) != 0 && mkdir(out.c_str(), 0777) != 0) return fail(out + ": cannot create the folder (" + std::strerror(errno) + ")");
    if (stat(out.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return fail(out + ": not a folder (--frames writes one PNG per frame into it)");
  }

  Status error;
  std::unique_ptr<gl::Context> context = gl::Context::create_headless(error, {.debug = false});
  if (!context) return fail("no GPU context: " + error.message);
  gl::Renderer renderer;
  if (error = renderer.init(); !error) return fail(error.message);
  gl::CharacterGpu gpu;
  if (error = gpu.upload(character, smoothing); !error) return fail(error.message);
  gl::RenderTarget target;
  if (error = target.create(width, height, samples); !error) return fail(error.message);

  std::vector<float> times;
  if (frames)
    for (int f = frame_a; f <= frame_b; ++f) times.push_back(float(f) / fps);
  else
    times.push_back(time);

  // One camera for the whole sequence: framing the deformed mesh at up to 9 of its times.
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  io::Pose pose;
  const size_t step = std::max<size_t>(1, times.size() / 8);
  std::vector<size_t> framing;
  for (size_t i = 0; i < times.size(); i += step) framing.push_back(i);
  if (framing.back() + 1 != times.size()) framing.push_back(times.size() - 1);
  for (size_t i : framing) {
    io::evaluate_pose(character.scene, animation, times[i], pose);
    gl::expand_bounds(character, pose, lo, hi);
  }
  gl::DrawDesc desc;
  desc.view = view;
  desc.camera = gl::frame_box(lo, hi, yaw, pitch);

  // A sequence past the end of the animation (and of the rig's curves) repeats the last pose: say so.
  if (frames) {
    float end = animation >= 0 ? character.scene.animations[size_t(animation)].duration : 0.0f;
    if (character.has_rig) end = std::max(end, io::last_key_time(character.rig));
    if (times.back() > end + 1e-4f)
      std::fprintf(stderr, "wrinkles render: warning: frames after %.3f s (frame %d at %.3g fps) are past the end of the animation and repeat its last pose\n",
                   double(end), int(std::ceil(end * fps)), double(fps));
  }

  install_stop_handler();
  const auto started = std::chrono::steady_clock::now();
  auto last_report = started;
  std::vector<uint8_t> pixels;
  Font font;
  bool font_tried = false;
  for (size_t i = 0; i < times.size(); ++i) {
    io::evaluate_pose(character.scene, animation, times[i], pose);
    gpu.set_pose(character, pose);
    gpu.update_weights(renderer,
                       {.path = path, .gain_stretch = character.gain_stretch, .gain_compress = character.gain_compress,
                        .texture_size = texture_size, .blur_radius = blur_radius});
    gl::Material material = gpu.material(character, pose, times[i]);
    material.animated = animated;
    material.dynamic = dynamic && character.dynamic;
    gpu.draw(renderer, character, material, desc, target);
    target.read_rgba8(pixels);
    if (view == gl::View::weights && legend) {
      if (!font.loaded() && !font_tried) {
        font_tried = true;
        if (std::string e = font.load(default_font_path()); !e.empty()) std::fprintf(stderr, "wrinkles render: warning: %s (legend without text)\n", e.c_str());
      }
      draw_legend(pixels, width, height, &font);
    }
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04d.png", frame_a + int(i));
    const std::string file_out = frames ? out + name : out;
    if (Status e = io::write_image(file_out, {pixels.data(), width, height, 4, 8, 0}); !e) {
      if (frames && i > 0)
        std::fprintf(stderr, "wrinkles render: the %zu frames before it (frame_%04d.png .. frame_%04d.png) are complete\n", i, frame_a,
                     frame_a + int(i) - 1);
      return fail(e.message);
    }
    if (stop_requested()) {
      std::fprintf(stderr, "wrinkles render: interrupted after %zu of %zu frames; the frames written (%s/frame_%04d.png .. frame_%04d.png) are complete\n",
                   i + 1, times.size(), out.c_str(), frame_a, frame_a + int(i));
      return 130;
    }
    const auto now = std::chrono::steady_clock::now();
    if (frames && i + 1 < times.size() && now - last_report > std::chrono::seconds(2)) {
      const double spent = std::chrono::duration<double>(now - started).count();
      std::fprintf(stderr, "wrinkles render: frame %zu of %zu, about %.0f s left\n", i + 1, times.size(), spent / double(i + 1) * double(times.size() - i - 1));
      last_report = now;
    }
  }
  if (!context->check_errors("rendering")) {
    for (const std::string& m : context->take_messages()) std::fprintf(stderr, "wrinkles render: %s\n", m.c_str());
    return fail("the GL reported errors while rendering");
  }
  size_t deformed = 0;
  for (const io::CharacterPart& part : character.parts) deformed += part.deformed;
  const std::string what = std::to_string(character.parts.size()) + (character.parts.size() == 1 ? " node" : " nodes") + ", " +
                           std::to_string(deformed) + " deformed";
  if (frames)
    std::printf("wrote %zu frames to %s/ (%ux%u, %s, %s path, %s)\n", times.size(), out.c_str(), width, height, what.c_str(),
                to_string(path), context->renderer().c_str());
  else
    std::printf("wrote %s (%ux%u, %s, %s path, %s)\n", out.c_str(), width, height, what.c_str(), to_string(path),
                context->renderer().c_str());
  return 0;
}

}  // namespace wr::tools
