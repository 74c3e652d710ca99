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
#include "wrinkles/io/atomic_file.h"
#include "character_gpu.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/renderer.h"
#include "character.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/png.h"

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles render FILE.glb|FILE.gltf|RIG.json --out OUT.png|DIR\n"
    "                       [--animation NAME|INDEX] [--time T | --frames A:B [--fps F]] [--size WxH]\n"
    "                       [--path geometry|compute|texture]\n"
    "                       [--view shaded|weights|masks|seams|normals|influence|color|occlusion]\n"
    "                       [--smoothing angle|uniform|none|vertex-index] [--no-animated] [--no-dynamic]\n"
    "                       [--gain-stretch G] [--gain-compress G] [--blend MODE] [--yaw DEG] [--pitch DEG]\n"
    "                       [--samples N] [--texture-size N] [--blur-radius TEXELS] [--node NAME|INDEX]...\n"
    "                       [--no-legend] [--top-k K] [--no-layers] [--measure area|edge|directional] [--iterations N]\n"
    "                       [--power G] [--temporal-attack S] [--temporal-release S] [--step S]\n"
    "                       [--no-generic-maps]\n"
    "Renders the character on the GPU. --time writes one image to OUT.png (or OUT.jpg); --frames A:B writes frames A..B\n"
    "(time = frame / fps, default fps 24) to DIR/frame_NNNN.png. A rig file brings the wrinkle maps,\n"
    "masks, region weights and colour / occlusion layers (--no-layers: off; --view color and occlusion\n"
    "show them as composite bakes its colour and occlusion layers); a glTF alone shows its normal texture and its\n"
    "dynamic wrinkles through built-in generic wrinkle maps, tiled to the mesh's UV density\n"
    "(--no-generic-maps: flat maps; --view weights shows the weights themselves). Defaults: the first animation, time 0, 960x540, the compute path, the rig's\n"
    "smoothing (angle), yaw 35, pitch 10, 4x multisampling, every mesh node of the scene (deformed ones\n"
    "with dynamic wrinkles, static ones unwrinkled); --node (repeatable) draws only the nodes named.\n"
    "--view weights shows the signed weight as ColorBrewer's RdBu (blue stretch, white 0, red compress)\n"
    "with a legend bar in the bottom-left corner (--no-legend: none). --top-k K: only the K regions of\n"
    "largest |weight| shade animated wrinkles (default: the rig's top_k, 0 = all). Beyond the talk (the\n"
    "compute path; over the rig's dynamic settings): --measure, --iterations, --power and temporal\n"
    "smoothing, simulated from 0 s at --step (default 1/60 s) up to each frame, so a frame never depends\n"
    "on where the render started.\n";

int fail(const std::string& message, int code = 1) { return report("render", message, code); }

// What the command line asked for.
struct RenderOptions {
  std::string file, out, animation_name;
  std::vector<std::string> nodes;
  float time = 0, fps = 24, yaw = 35, pitch = 10, gain_stretch = -1, gain_compress = -1, blur_radius = 4;
  int frame_a = 0, frame_b = -1, top_k = -1;  // top_k -1: the rig's
  bool frames = false, has_time = false, animated = true, dynamic = true, smoothing_given = false,
       blend_given = false;
  bool legend = true, layers = true, generic_maps = true;
  uint32_t width = 960, height = 540, samples = 4, texture_size = 256;
  gl::WeightPath path = gl::WeightPath::compute;
  gl::View view = gl::View::shaded;
  Smoothing smoothing = Smoothing::angle;
  Blend blend = Blend::whiteout;
  std::vector<std::pair<std::string, std::string>>
      strain_args;  // the beyond-the-talk options, applied over the rig's
  float step = 1.0f / 60;
};

// One option into `o`; false (and the message printed) when its value is bad.
bool render_option(const std::string& a, const char* v, RenderOptions& o) {
  auto number = [&](float& dst, float lo, float hi) { return number_option("render", a, v, dst, lo, hi); };
  auto whole = [&](uint32_t& dst, float lo, float hi) {
    float f;
    if (!parse_float(v, f) || f < lo || f > hi || f != std::floor(f))
      return fail(a + " must be a whole number in [" + std::to_string(int(lo)) + ", " +
                      std::to_string(int(hi)) + "], got '" + v + "'",
                  2),
             false;
    dst = uint32_t(f);
    return true;
  };
  StrainOptions check;
  bool ok = true;
  if (strain_option("render", a, v, check, o.step, ok)) {
    if (a != "--step") o.strain_args.emplace_back(a, v);
    return ok;
  }
  if (a == "--no-animated")
    o.animated = false;
  else if (a == "--no-dynamic")
    o.dynamic = false;
  else if (a == "--no-legend")
    o.legend = false;
  else if (a == "--no-generic-maps")
    o.generic_maps = false;
  else if (a == "--no-layers")
    o.layers = false;
  else if (a == "--out")
    o.out = v;
  else if (a == "--node")
    o.nodes.push_back(v);
  else if (a == "--animation")
    o.animation_name = v;
  else if (a == "--time") {
    o.has_time = true;
    return number(o.time, 0, kMaxTime);
  } else if (a == "--fps")
    return number(o.fps, 0.001f, 10000);
  else if (a == "--frames") {
    if (!frames_option("render", v, o.frame_a, o.frame_b)) return false;
    o.frames = true;
  } else if (a == "--size")
    return size_option("render", v, o.width, o.height);
  else if (a == "--path")
    return enum_option("render", a, v, o.path);
  else if (a == "--view")
    return enum_option("render", a, v, o.view);
  else if (a == "--smoothing") {
    o.smoothing_given = true;
    return enum_option("render", a, v, o.smoothing);
  } else if (a == "--blend") {
    o.blend_given = true;
    return enum_option("render", a, v, o.blend);
  } else if (a == "--gain-stretch")
    return number(o.gain_stretch, 0, 100);
  else if (a == "--gain-compress")
    return number(o.gain_compress, 0, 100);
  else if (a == "--yaw")
    return number(o.yaw, -360, 360);
  else if (a == "--pitch")
    return number(o.pitch, -89, 89);
  else if (a == "--samples")
    return whole(o.samples, 1, 16);
  else if (a == "--texture-size")
    return whole(o.texture_size, 8, 4096);
  else if (a == "--blur-radius")
    return number(o.blur_radius, 0, 256);
  else if (a == "--top-k") {
    float k;
    if (!parse_float(v, k) || k < 0 || k > 1e6f || k != float(int(k))) {
      fail("--top-k must be a whole number >= 0, got '" + std::string(v) + "'", 2);
      return false;
    }
    o.top_k = int(k);
  } else {
    fail("unknown option '" + a + "' (try --help)", 2);
    return false;
  }
  return true;
}

// The command line into `o`: -1 to go on, else the exit code.
int parse_render(int argc, char** argv, RenderOptions& o) {
  CommandLine cl(render_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  o.file = cl.file();
  for (const auto& [a, value] : cl.options())
    if (!render_option(a, value.c_str(), o)) return 2;
  if (o.file.empty()) return fail("no input file (try --help)", 2);
  if (o.out.empty()) return fail("--out is required (OUT.png, or a folder with --frames)", 2);
  if (o.frames && o.has_time) return fail("give --time or --frames, not both", 2);
  while (o.out.size() > 1 && o.out.back() == '/') o.out.pop_back();
  if (o.frames && io::image_format(o.out) != io::ImageFormat::none)
    return fail("--frames writes one PNG per frame into a folder; --out " + o.out +
                    " names an image (give a folder, e.g. frames/)",
                2);
  if (!o.frames && io::image_format(o.out) == io::ImageFormat::none)
    return fail("--out " + o.out + ": the name must end in .png, .jpg or .jpeg (the format is chosen by it)",
                2);
  return -1;
}

// The character, with the command line's settings over the rig's; -1 to go on, else the exit code.
int load_render_character(const RenderOptions& o, io::Character& character, int& animation) {
  std::vector<std::string> warnings;
  if (Status error = io::load_character(o.file, character, warnings, o.nodes); !error)
    return fail(error.message);
  for (const std::string& w : warnings) std::fprintf(stderr, "wrinkles render: warning: %s\n", w.c_str());
  if (o.generic_maps) io::add_generic_maps(character);
  animation = character.scene.animations.empty() ? -1 : 0;
  if (!o.animation_name.empty()) {
    animation = find_animation(character.scene, o.animation_name);
    if (animation < 0)
      return fail(o.file + ": no animation named or numbered '" + o.animation_name + "' (" +
                  std::to_string(character.scene.animations.size()) + " animations)");
  }
  if (o.blend_given) character.blend = o.blend;
  if (o.gain_stretch >= 0) character.gain_stretch = o.gain_stretch;
  if (o.gain_compress >= 0) character.gain_compress = o.gain_compress;
  if (o.top_k >= 0) character.rig.top_k = uint32_t(o.top_k);
  float unused_step = 0;
  bool ok = true;
  for (const auto& [a, v] : o.strain_args)
    strain_option("render", a, v.c_str(), character.strain, unused_step, ok);
  if (Status e = validate(character.strain); !e) return fail(e.message, 2);
  if (character.strain.temporal()) {  // simulated from 0 at --step up to the last frame
    uint64_t vertices = 0;
    for (const io::CharacterPart& part : character.parts)
      vertices += part.deformed ? part.mesh.vertex_count() : 0;
    if (!simulation_fits("render", o.frames ? double(o.frame_b) / double(o.fps) : double(o.time),
                         double(o.step), vertices))
      return 2;
  }
  if (o.frames) {
    struct stat st;
    if (stat(o.out.c_str(), &st) != 0 && mkdir(o.out.c_str(), 0777) != 0)
      return fail(o.out + ": cannot create the folder (" + std::strerror(errno) + ")");
    if (stat(o.out.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      return fail(o.out + ": not a folder (--frames writes one PNG per frame into it)");
    io::remove_stale_temporaries(o.out);  // a killed earlier run's partial frames
  }
  return -1;
}

// One camera for the whole sequence: framing the deformed mesh at up to 9 of its times.
gl::Camera sequence_camera(const RenderOptions& o, const io::Character& character, int animation,
                           const std::vector<float>& times) {
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  io::Pose pose;
  const size_t step = std::max<size_t>(1, times.size() / 8);
  std::vector<size_t> framing;
  for (size_t i = 0; i < times.size(); i += step) framing.push_back(i);
  if (framing.back() + 1 != times.size()) framing.push_back(times.size() - 1);
  for (size_t i : framing) {
    io::character_pose(character, animation, times[i], pose);
    gl::expand_bounds(character, pose, lo, hi);
  }
  return gl::frame_box(lo, hi, o.yaw, o.pitch);
}

// A sequence past the end of the animation (and of the rig's curves and capture take) repeats the last pose: say so.
void warn_past_the_end(const RenderOptions& o, const io::Character& character, int animation,
                       float last_time) {
  float end = animation >= 0 ? character.scene.animations[size_t(animation)].duration : 0.0f;
  if (character.has_rig) end = std::max({end, io::last_key_time(character.rig), character.take.duration()});
  if (last_time > end + 1e-4f)
    std::fprintf(
        stderr,
        "wrinkles render: warning: frames after %.3f s (frame %d at %.3g fps) are past the end of the animation and repeat its last pose\n",
        double(end), int(std::ceil(end * o.fps)), double(o.fps));
}

// The GL side of a render.
struct RenderGpu {
  std::unique_ptr<gl::Context> context;
  gl::Renderer renderer;
  gl::CharacterGpu gpu;
  gl::RenderTarget target;
};

// Draws, reads back and writes every frame: 0, or the exit code of a failure or an interruption.
int render_frames(const RenderOptions& o, io::Character& character, int animation,
                  const std::vector<float>& times, const gl::DrawDesc& desc, RenderGpu& g) {
  const auto started = std::chrono::steady_clock::now();
  auto last_report = started;
  std::vector<uint8_t> pixels;
  Font font;
  bool font_tried = false;
  io::Pose pose;
  gl::WeightSettings settings{.path = o.path,
                              .gain_stretch = character.gain_stretch,
                              .gain_compress = character.gain_compress,
                              .texture_size = o.texture_size,
                              .blur_radius = o.blur_radius,
                              .strain = character.strain};
  float simulated = 0;  // temporal smoothing: the last time simulated, on the grid of k * --step from 0
  bool simulating = false;
  for (size_t i = 0; i < times.size(); ++i) {
    if (character.strain.temporal()) {  // the steps before this frame: the times `weights` visits too
      std::vector<float> steps = io::simulation_steps(simulating ? simulated : -1.0f, times[i], o.step);
      steps.pop_back();  // the frame's own time, below
      for (const float t : steps) {
        io::character_pose(character, animation, t, pose);
        g.gpu.set_pose(character, pose);
        settings.dt = simulating ? t - simulated : 0.0f;
        if (Status refused = g.gpu.update_weights(g.renderer, settings); !refused)
          return fail(refused.message, 2);
        simulated = t;
        simulating = true;
      }
    }
    io::character_pose(character, animation, times[i], pose);
    g.gpu.set_pose(character, pose);
    settings.dt = simulating ? times[i] - simulated : 0.0f;
    if (Status refused = g.gpu.update_weights(g.renderer, settings); !refused)
      return fail(refused.message, 2);
    simulated = times[i];
    simulating = true;
    gl::Material material = g.gpu.material(character, pose, times[i]);
    material.animated = o.animated;
    material.layers = o.layers;
    material.dynamic = o.dynamic && character.dynamic;
    g.gpu.draw(g.renderer, character, material, desc, g.target);
    g.target.read_rgba8(pixels);
    if (o.view == gl::View::weights && o.legend) {
      if (!font.loaded() && !font_tried) {
        font_tried = true;
        if (std::string e = font.load(default_font_path()); !e.empty())
          std::fprintf(stderr, "wrinkles render: warning: %s (legend without text)\n", e.c_str());
      }
      draw_legend(pixels, o.width, o.height, &font);
    }
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04d.png", o.frame_a + int(i));
    if (Status e =
            io::write_image(o.frames ? o.out + name : o.out, {pixels.data(), o.width, o.height, 4, 8, 0});
        !e) {
      if (o.frames && i > 0)
        std::fprintf(
            stderr,
            "wrinkles render: the %zu frames before it (frame_%04d.png .. frame_%04d.png) are complete\n", i,
            o.frame_a, o.frame_a + int(i) - 1);
      return fail(e.message);
    }
    if (stop_requested()) {
      std::fprintf(
          stderr,
          "wrinkles render: interrupted after %zu of %zu frames; the frames written (%s/frame_%04d.png .. frame_%04d.png) are complete\n",
          i + 1, times.size(), o.out.c_str(), o.frame_a, o.frame_a + int(i));
      return 130;
    }
    const auto now = std::chrono::steady_clock::now();
    if (o.frames && i + 1 < times.size() && now - last_report > std::chrono::seconds(2)) {
      const double spent = std::chrono::duration<double>(now - started).count();
      std::fprintf(stderr, "wrinkles render: frame %zu of %zu, about %.0f s left\n", i + 1, times.size(),
                   spent / double(i + 1) * double(times.size() - i - 1));
      last_report = now;
    }
  }
  return 0;
}

}  // namespace

const CommandSpec& render_command() {
  static const CommandSpec spec{
      "render",
      "images of a character with wrinkles on the GPU (headless OpenGL 4.5)",
      kUsage,
      {"--out",
       "--node",
       "--animation",
       "--time",
       "--fps",
       "--frames",
       "--size",
       "--path",
       "--view",
       "--smoothing",
       "--blend",
       "--gain-stretch",
       "--gain-compress",
       "--yaw",
       "--pitch",
       "--samples",
       "--texture-size",
       "--blur-radius",
       "--top-k",
       "--measure",
       "--iterations",
       "--power",
       "--temporal-attack",
       "--temporal-release",
       "--step"},
      {"--no-animated", "--no-dynamic", "--no-legend", "--no-layers", "--no-generic-maps"},
      true};
  return spec;
}

int render(int argc, char** argv) {
  RenderOptions o;
  if (const int r = parse_render(argc, argv, o); r >= 0) return r;
  if (o.frames) poll_stop_requests();  // a sequence stops cleanly between frames
  io::Character character;
  int animation = -1;
  if (const int r = load_render_character(o, character, animation); r >= 0) return r;

  RenderGpu g;
  Status error;
  g.context = gl::Context::create_headless(error, {.debug = false});
  if (!g.context) return fail("no GPU context: " + error.message);
  if (error = g.renderer.init(); !error) return fail(error.message);
  if (error = g.gpu.upload(character, o.smoothing_given ? o.smoothing : character.smoothing); !error)
    return fail(error.message);
  if (error = g.target.create(o.width, o.height, o.samples); !error) return fail(error.message);
  if (!g.gpu.parts.empty())
    if (error = gl::Renderer::supports(g.gpu.parts[0]->mesh, {.path = o.path, .strain = character.strain});
        !error)
      return fail(error.message, 2);

  std::vector<float> times;
  if (o.frames)
    for (int f = o.frame_a; f <= o.frame_b; ++f) times.push_back(float(f) / o.fps);
  else
    times.push_back(o.time);
  gl::DrawDesc desc;
  desc.view = o.view;
  desc.camera = sequence_camera(o, character, animation, times);
  if (o.frames) warn_past_the_end(o, character, animation, times.back());
  if (const int r = render_frames(o, character, animation, times, desc, g); r != 0) return r;

  if (!g.context->check_errors("rendering")) {
    for (const std::string& m : g.context->take_messages())
      std::fprintf(stderr, "wrinkles render: %s\n", m.c_str());
    return fail("the GL reported errors while rendering");
  }
  size_t deformed = 0;
  for (const io::CharacterPart& part : character.parts) deformed += part.deformed;
  const std::string what = std::to_string(character.parts.size()) +
                           (character.parts.size() == 1 ? " node" : " nodes") + ", " +
                           std::to_string(deformed) + " deformed";
  const char* generic = character.generic_maps ? "; generic wrinkle maps: give a rig for your own" : "";
  if (o.frames)
    std::printf("wrinkles render: wrote %zu frames to %s/ (%ux%u, %s, %s path, %s)%s\n", times.size(),
                o.out.c_str(), o.width, o.height, what.c_str(), to_string(o.path),
                g.context->renderer().c_str(), generic);
  else
    std::printf("wrinkles render: wrote %s (%ux%u, %s, %s path, %s)%s\n", o.out.c_str(), o.width, o.height,
                what.c_str(), to_string(o.path), g.context->renderer().c_str(), generic);
  return 0;
}

}  // namespace wr::tools
