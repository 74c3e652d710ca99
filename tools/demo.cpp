// `wrinkles demo`: the whole talk on two built-in scenes, headless. Writes the scenes as files
// (DIR/assets), renders their animations (DIR/sleeve/, DIR/face/, and MP4s when ffmpeg is installed)
// and a labelled contact sheet comparing the techniques on one frame (DIR/contact-sheet.png).
// Every file is written atomically; if the run fails or is interrupted (SIGINT, SIGTERM), it removes
// every file and folder it created, so it leaves either a complete result or nothing.
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "args.h"
#include "cli.h"
#include "interrupt.h"
#include "commands.h"
#include "demo_scenes.h"
#include "label.h"
#include "wrinkles/gl/character_gpu.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/character.h"
#include "wrinkles/io/png.h"

extern char** environ;

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles demo [--out DIR] [--size WxH] [--frames N]\n"
    "Renders the built-in scenes on the GPU (headless; llvmpipe works): a bending sleeve (dynamic\n"
    "wrinkles) and a face going neutral -> surprise -> lemon face (animated wrinkles). Writes into DIR\n"
    "(default wrinkles-demo): contact-sheet.png (the techniques side by side on one frame), sleeve/ and\n"
    "face/ (N frames each; default 24 a second: 48 for the 2 s sleeve, 96 for the 4 s face; at WxH,\n"
    "default 640x360), sleeve.mp4 and face.mp4 (24 fps by default) when ffmpeg\n"
    "is installed, and assets/ (the scenes as glTF + PNG + rig files, for Blender or `wrinkles render`).\n";

int fail(const std::string& message, int code = 1) { return report("demo", message, code); }

// What this run created, removed again unless the run completes.
struct Created {
  std::vector<std::string> files, folders;
  bool keep = false;
  ~Created() {
    if (keep) return;
    for (auto it = files.rbegin(); it != files.rend(); ++it) std::remove(it->c_str());
    for (auto it = folders.rbegin(); it != folders.rend(); ++it) rmdir(it->c_str());
  }
};

std::string make_folder(const std::string& path, Created& created) {
  struct stat st;
  if (stat(path.c_str(), &st) == 0) return S_ISDIR(st.st_mode) ? "" : path + ": exists and is not a folder";
  if (mkdir(path.c_str(), 0777) != 0) return path + ": cannot create the folder (" + std::strerror(errno) + ")";
  created.folders.push_back(path);
  return "";
}

std::string find_in_path(const char* program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  for (;;) {
    const size_t colon = dirs.find(':', start);
    const std::string candidate = dirs.substr(start, colon - start) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string::npos) return "";
    start = colon + 1;
  }
}

// Runs a program and waits; its exit status, or -1.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Scene {
  io::Character character;
  gl::CharacterGpu gpu;
  int animation = -1;
  gl::Camera camera;
};

Status load_scene(const std::string& rig, Smoothing smoothing, float yaw, float pitch, float zoom,
                       const std::vector<float>& framing_times, Scene& s) {
  std::vector<std::string> warnings;
  if (Status e = io::load_character(rig, s.character, warnings); !e) return e;
  s.animation = s.character.scene.animations.empty() ? -1 : 0;
  if (Status e = s.gpu.upload(s.character, smoothing); !e) return e;
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  io::Pose pose;
  for (float t : framing_times) {
    io::evaluate_pose(s.character.scene, s.animation, t, pose);
    gl::expand_bounds(s.character, pose, lo, hi);
  }
  s.camera = gl::frame_box(lo, hi, yaw, pitch, 28);
  for (int k = 0; k < 3; ++k) s.camera.eye[k] = s.camera.target[k] + (s.camera.eye[k] - s.camera.target[k]) / zoom;
  s.camera.near_plane /= zoom;
  return {};
}

struct Look {
  gl::WeightPath path = gl::WeightPath::compute;
  gl::View view = gl::View::shaded;
  bool animated = true, dynamic = true;
};

// A close-up of the sleeve's UV seam where the talk's artefact is largest at `time`: the seam vertex
// (one that shares its point with another) whose vertex-index weight differs most from its angle
// weight, seen from the scene camera's direction at a quarter of its distance.
gl::Camera seam_camera(const Scene& s, float time) {
  const io::CharacterPart& part = s.character.parts.at(0);
  io::Pose pose;
  io::evaluate_pose(s.character.scene, s.animation, time, pose);
  std::vector<std::vector<float>> per_primitive;
  io::deform_instance(s.character.scene, part.node, pose, per_primitive);
  std::vector<float> deformed, w(part.mesh.vertex_count()), wi(part.mesh.vertex_count());
  io::concatenate(per_primitive, deformed);
  Topology by_point, by_index;
  expect_valid(build_topology(by_point, part.mesh.indices, part.mesh.rest.data(), part.mesh.vertex_count(), 0));
  expect_valid(build_topology(by_index, part.mesh.indices, part.mesh.rest.data(), part.mesh.vertex_count(), 0,
                              {.smoothing = Smoothing::vertex_index}));
  WeightScratch scratch(by_point, 1), scratch_index(by_index, 1);
  compute_weights(w, {}, by_point, deformed.data(), 0, {}, scratch);
  compute_weights(wi, {}, by_index, deformed.data(), 0, {}, scratch_index);
  std::vector<uint32_t> per_point(by_point.point_count(), 0);
  for (uint32_t p : by_point.point_ids()) ++per_point[p];
  size_t best = 0;
  for (size_t v = 0; v < w.size(); ++v)
    if (per_point[by_point.point_ids()[v]] > 1 && std::fabs(wi[v] - w[v]) > std::fabs(wi[best] - w[best])) best = v;
  const io::Mat4 m = gl::display_transform(s.character, part, pose);
  gl::Camera c = s.camera;
  const float* p = &deformed[3 * best];
  for (int k = 0; k < 3; ++k) {
    c.target[k] = m[size_t(k)] * p[0] + m[size_t(4 + k)] * p[1] + m[size_t(8 + k)] * p[2] + m[size_t(12 + k)];
    c.eye[k] = c.target[k] + (s.camera.eye[k] - s.camera.target[k]) * 0.25f;
  }
  c.near_plane *= 0.25f;
  return c;
}

void render(gl::Renderer& renderer, Scene& s, float time, const Look& look, gl::RenderTarget& target, std::vector<uint8_t>& rgba,
            const gl::Camera* camera = nullptr) {
  io::Pose pose;
  io::evaluate_pose(s.character.scene, s.animation, time, pose);
  s.gpu.set_pose(s.character, pose);
  s.gpu.update_weights(renderer, {.path = look.path, .gain_stretch = s.character.gain_stretch,
                                               .gain_compress = s.character.gain_compress});
  gl::Material m = s.gpu.material(s.character, pose, time);
  m.animated = look.animated;
  m.dynamic = look.dynamic && s.character.dynamic;
  gl::DrawDesc desc;
  desc.view = look.view;
  desc.camera = camera ? *camera : s.camera;
  s.gpu.draw(renderer, s.character, m, desc, target);
  target.read_rgba8(rgba);
}

}  // namespace

int demo(int argc, char** argv) {
  std::string out = "wrinkles-demo";
  uint32_t width = 640, height = 360, frames = 0;  // 0: 24 a second of each scene
  CommandLine cl("demo", kUsage, {"--out", "--size", "--frames"}, {}, false);
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [a, value] : cl.options()) {
    const char* v = value.c_str();
    if (a == "--out") out = v;
    else if (a == "--size") {
      if (!size_option("demo", v, width, height)) return 2;
    } else if (a == "--frames") {
      float f;
      if (!parse_float(v, f) || f < 1 || f > 10000 || f != float(int(f))) return fail("--frames must be a whole number in [1, 10000], got '" + std::string(v) + "'", 2);
      frames = uint32_t(f);
    } else return fail("unknown option '" + a + "' (try --help)", 2);
  }
  while (out.size() > 1 && out.back() == '/') out.pop_back();

  install_stop_handler();
  Created created;
  auto interrupted = [&]() {
    std::fprintf(stderr, "wrinkles demo: interrupted; removed the %zu files it had written\n", created.files.size());
    return 130;
  };

  std::printf("wrinkles demo: writing into %s/\n", out.c_str());
  std::fflush(stdout);
  for (const std::string& f : {out, out + "/assets", out + "/sleeve", out + "/face"})
    if (std::string e = make_folder(f, created); !e.empty()) return fail(e);
  DemoAssets assets;
  if (std::string e = write_demo_assets(out + "/assets", assets, created.files); !e.empty()) return fail(e);
  std::printf("  scenes written to %s/assets (glTF, PNG maps and masks, rig files)\n", out.c_str());
  std::fflush(stdout);

  Status error;
  std::unique_ptr<gl::Context> context = gl::Context::create_headless(error, {.debug = false});
  if (!context) return fail("no GPU context: " + error.message);
  gl::Renderer renderer;
  if (error = renderer.init(); !error) return fail(error.message);

  std::vector<float> sleeve_times, face_times;
  const uint32_t sleeve_frames = frames ? frames : uint32_t(std::lround(assets.sleeve_duration * 24.0f));
  const uint32_t face_frames = frames ? frames : uint32_t(std::lround(assets.face_duration * 24.0f));
  for (uint32_t f = 0; f < sleeve_frames; ++f) sleeve_times.push_back(assets.sleeve_duration * float(f) / float(sleeve_frames));
  for (uint32_t f = 0; f < face_frames; ++f) face_times.push_back(assets.face_duration * float(f) / float(face_frames));
  const std::vector<float> sleeve_framing = {assets.sleeve_full_bend};
  Scene sleeve, face;
  // The sleeve from the side where the UV seam runs (45 degrees round from -Z), its elbow in profile.
  if (error = load_scene(assets.sleeve_rig, Smoothing::angle, 115, 20, 1.5f, sleeve_framing, sleeve); !error) return fail(error.message);
  if (error = load_scene(assets.face_rig, Smoothing::angle, 20, 5, 1.15f, {0.0f}, face); !error) return fail(error.message);

  gl::RenderTarget target;
  if (error = target.create(width, height, 4); !error) return fail(error.message);
  std::vector<uint8_t> rgba;
  struct Sequence {
    const char* name;
    Scene* scene;
    const std::vector<float>* times;
    float duration;
  } sequences[] = {{"sleeve", &sleeve, &sleeve_times, assets.sleeve_duration}, {"face", &face, &face_times, assets.face_duration}};
  for (const Sequence& seq : sequences) {
    for (size_t f = 0; f < seq.times->size(); ++f) {
      if (stop_requested()) return interrupted();
      render(renderer, *seq.scene, (*seq.times)[f], {}, target, rgba);
      char name[64];
      std::snprintf(name, sizeof name, "/%s/frame_%04zu.png", seq.name, f);
      const std::string path = out + name;
      if (Status e = io::write_png(path, {rgba.data(), width, height, 4, 8, 0}); !e) return fail(e.message);
      created.files.push_back(path);
      if ((f + 1) % 12 == 0 || f + 1 == seq.times->size()) {
        std::printf("  %s: %zu/%zu frames\n", seq.name, f + 1, seq.times->size());
        std::fflush(stdout);
      }
    }
  }

  // The contact sheet: the same sleeve frame (full bend) by each technique, and the face's
  // expressions. Panels are half the frame size, each under a label.
  const uint32_t pw = std::max(64u, width / 2), ph = std::max(48u, height / 2), band = 26, columns = 6, title = 34;
  const uint32_t sheet_w = columns * pw, sheet_h = title + 2 * (band + ph);
  std::vector<uint8_t> sheet(size_t(sheet_w) * sheet_h * 4, 0);
  for (size_t i = 0; i < sheet.size(); i += 4) sheet[i] = 24, sheet[i + 1] = 26, sheet[i + 2] = 30, sheet[i + 3] = 255;
  Font font;
  if (std::string e = font.load(default_font_path()); !e.empty()) std::fprintf(stderr, "wrinkles demo: warning: %s; no labels\n", e.c_str());
  const uint8_t white[3] = {235, 235, 235}, grey[3] = {150, 155, 160};
  font.draw(sheet, sheet_w, sheet_h, 10, 24, "wrinkles: Real-Time Wrinkles (Oat, SIGGRAPH 2007) - top: dynamic wrinkles on a bending sleeve; bottom: animated wrinkles on a face", 17, white);
  gl::RenderTarget panel_target, inset_target;
  if (error = panel_target.create(pw, ph, 4); !error) return fail(error.message);
  // Seam close-ups in the corner of the sleeve's shaded panels, so the seam artefacts read at a glance.
  const uint32_t iw = std::max(16u, pw * 2 / 5), ih = std::max(16u, ph * 2 / 5);
  if (error = inset_target.create(iw, ih, 4); !error) return fail(error.message);
  const gl::Camera seam = seam_camera(sleeve, assets.sleeve_full_bend);
  std::vector<uint8_t> inset;
  struct Panel {
    Scene* scene;
    float time;
    Look look;
    Smoothing smoothing;
    const char* label;
  };
  const float bend = assets.sleeve_full_bend;
  const Panel panels[] = {
      {&sleeve, bend, {.animated = false, .dynamic = false}, Smoothing::angle, "no wrinkles"},
      {&sleeve, bend, {.animated = false}, Smoothing::none, "dynamic: none (faceted)"},
      {&sleeve, bend, {.animated = false}, Smoothing::vertex_index, "dynamic: vertex-index (seam)"},
      {&sleeve, bend, {.animated = false}, Smoothing::angle, "dynamic: angle (point ids)"},
      {&sleeve, bend, {.path = gl::WeightPath::texture, .animated = false}, Smoothing::angle, "texture smoothing (seam)"},
      {&sleeve, bend, {.view = gl::View::weights}, Smoothing::angle, "weights: blue stretch, red compress"},
      {&face, 0.0f, {.animated = false, .dynamic = false}, Smoothing::angle, "no wrinkles"},
      {&face, assets.face_surprise, {}, Smoothing::angle, "animated: surprise (stretch)"},
      {&face, assets.face_lemon, {}, Smoothing::angle, "animated: lemon face (compress)"},
      {&face, assets.face_lemon, {.view = gl::View::masks}, Smoothing::angle, "region masks (4)"},
      {&face, assets.face_surprise, {.view = gl::View::weights}, Smoothing::angle, "weights at surprise"},
      {&face, assets.face_lemon, {.view = gl::View::weights}, Smoothing::angle, "weights at lemon face"},
  };
  for (size_t p = 0; p < std::size(panels); ++p) {
    if (stop_requested()) return interrupted();
    const Panel& panel = panels[p];
    Scene& s = *panel.scene;
    if (s.gpu.parts[0]->topology.smoothing() != panel.smoothing)
      if (error = s.gpu.upload(s.character, panel.smoothing); !error) return fail(error.message);
    render(renderer, s, panel.time, panel.look, panel_target, rgba);
    const uint32_t x0 = uint32_t(p % columns) * pw, y0 = title + uint32_t(p / columns) * (band + ph);
    font.draw(sheet, sheet_w, sheet_h, int(x0) + 8, int(y0) + 18, panel.label, 15, grey);
    for (uint32_t y = 0; y < ph; ++y)
      std::memcpy(&sheet[(size_t(y0 + band + y) * sheet_w + x0) * 4], &rgba[size_t(y) * pw * 4], size_t(pw) * 4);
    if (panel.scene == &sleeve && panel.look.view == gl::View::shaded && panel.look.dynamic) {
      // The weights there, by this panel's technique: smooth across the seam, or broken at it.
      Look close = panel.look;
      close.view = gl::View::weights;
      render(renderer, s, panel.time, close, inset_target, inset, &seam);
      const uint32_t ix = x0 + pw - iw - 6, iy = y0 + band + ph - ih - 6;
      for (uint32_t y = 0; y < ih + 2; ++y)
        for (uint32_t x = 0; x < iw + 2; ++x) {
          uint8_t* d = &sheet[(size_t(iy + y - 1) * sheet_w + (ix + x - 1)) * 4];
          const bool edge = y == 0 || x == 0 || y == ih + 1 || x == iw + 1;
          const uint8_t* src = edge ? grey : &inset[(size_t(y - 1) * iw + (x - 1)) * 4];
          d[0] = src[0], d[1] = src[1], d[2] = src[2], d[3] = 255;
        }
      const uint8_t dark[3] = {40, 40, 40};
      font.draw(sheet, sheet_w, sheet_h, int(ix) + 4, int(iy) + 13, "weights at the UV seam, 4x", 12, dark);
    }
  }
  const std::string sheet_path = out + "/contact-sheet.png";
  if (Status e = io::write_png(sheet_path, {sheet.data(), sheet_w, sheet_h, 4, 8, 0}); !e) return fail(e.message);
  created.files.push_back(sheet_path);
  std::printf("  contact sheet: %ux%u\n", sheet_w, sheet_h);

  // MP4s when ffmpeg is there (written beside, renamed into place).
  std::vector<std::string> videos;
  if (const std::string ffmpeg = find_in_path("ffmpeg"); !ffmpeg.empty()) {
    for (const Sequence& seq : sequences) {
      if (stop_requested()) return interrupted();
      const std::string video = out + "/" + seq.name + ".mp4", partial = out + "/." + seq.name + ".partial.mp4";
      created.files.push_back(partial);
      const std::string fps = std::to_string(double(seq.times->size()) / double(seq.duration));
      const int code = run_program({ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", fps, "-i",
                                    out + "/" + seq.name + "/frame_%04d.png", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                    "-pix_fmt", "yuv420p", "-f", "mp4", partial});
      if (stop_requested()) return interrupted();
      if (code != 0 || std::rename(partial.c_str(), video.c_str()) != 0) {
        std::remove(partial.c_str());
        std::fprintf(stderr, "wrinkles demo: warning: ffmpeg could not make %s (exit %d); the PNG frames are there\n", video.c_str(), code);
        continue;
      }
      created.files.back() = video;
      videos.push_back(video);
    }
  }
  if (!context->check_errors("the demo")) return fail("the GL reported errors while rendering");
  created.keep = true;
  std::printf("wrinkles demo: done (%s)\n", context->renderer().c_str());
  std::printf("  %s/contact-sheet.png   the techniques side by side\n", out.c_str());
  std::printf("  %s/sleeve/, %s/face/   %u and %u frames, %ux%u\n", out.c_str(), out.c_str(), sleeve_frames, face_frames, width, height);
  for (const std::string& v : videos) std::printf("  %s\n", v.c_str());
  if (videos.empty()) std::printf("  (no MP4: install ffmpeg for videos)\n");
  std::printf("  %s/assets/             sleeve.rig.json, face.rig.json and their glTF and PNG files;\n", out.c_str());
  std::printf("                         e.g. %s render %s/assets/face.rig.json --time 3 --out lemon.png\n", g_program, out.c_str());
  return 0;
}

}  // namespace wr::tools
