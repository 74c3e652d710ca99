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
#include <filesystem>
#include <string>
#include <vector>

#include "args.h"
#include "cli.h"
#include "interrupt.h"
#include "commands.h"
#include "demo_scenes.h"
#include "label.h"
#include "strain_plot.h"
#include "character_gpu.h"
#include <epoxy/gl.h>

#include "wrinkles/gl/context.h"
#include "wrinkles/gl/renderer.h"
#include "character.h"
#include "wrinkles/io/png.h"

extern char** environ;

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles demo [--out DIR] [--size WxH] [--frames N]\n"
    "Renders the built-in scenes on the GPU (headless; llvmpipe works): a bending sleeve (dynamic\n"
    "wrinkles) and a face made in Blender going neutral -> surprise -> smile -> lemon face (animated\n"
    "wrinkles). Writes into DIR (default wrinkles-demo): contact-sheet.png (the techniques side by\n"
    "side on one frame), sleeve/ and face/ (N frames each; default 24 a second: 48 for the 2 s sleeve,\n"
    "96 for the 4 s face; at WxH, default 640x360), sleeve.mp4 and face.mp4 (24 fps by default) when\n"
    "ffmpeg is installed, and assets/ (the scenes as glTF + PNG + rig files, for Blender or\n"
    "`wrinkles render`).\n";

// The folder the user asked for; the run writes into a staging sibling of it and moves the result in
// only when everything is written, so what DIR held before survives a failure or an interruption.
std::string g_target;

int fail(const std::string& message, int code = 1) {
  return report("demo", message + (g_target.empty() ? "" : "; " + g_target + " is unchanged"), code);
}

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
  if (mkdir(path.c_str(), 0777) != 0)
    return path + ": cannot create the folder (" + std::strerror(errno) + ")";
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
  for (int k = 0; k < 3; ++k)
    s.camera.eye[k] = s.camera.target[k] + (s.camera.eye[k] - s.camera.target[k]) / zoom;
  s.camera.near_plane /= zoom;
  return {};
}

struct Look {
  gl::WeightPath path = gl::WeightPath::compute;
  gl::View view = gl::View::shaded;
  bool animated = true, dynamic = true;
  StrainOptions strain = {};  // Beyond the talk (the second contact sheet)
  int only_channel =
      -1;              // directional: 0 shows s_u alone, 1 s_v alone (the other's roles go to an unused map)
  int animation = -1;  // the scene's animation index, or -1 for its default
  const std::vector<float>* vertex_weights = nullptr;  // drawn in place of the computed weights (the
                                                       // first part's; compute path)
};

// The sleeve's deformed positions at `time` and its weights by point (angle) and by vertex index (the
// talk's broken VertexID way), computed with the CPU core, and which vertices share their point.
struct SeamWeights {
  std::vector<float> deformed, by_point, by_index;
  std::vector<unsigned char> on_seam;
  io::Pose pose;
};

SeamWeights seam_weights(const Scene& s, float time) {
  const io::CharacterPart& part = s.character.parts.at(0);
  SeamWeights out;
  io::evaluate_pose(s.character.scene, s.animation, time, out.pose);
  std::vector<std::vector<float>> per_primitive;
  io::deform_instance(s.character.scene, part.node, out.pose, per_primitive);
  io::concatenate(per_primitive, out.deformed);
  const size_t n = part.mesh.vertex_count();
  out.by_point.resize(n);
  out.by_index.resize(n);
  Topology by_point, by_index;
  expect_valid(build_topology(by_point, part.mesh.indices, part.mesh.rest.data(), n, 0));
  expect_valid(build_topology(by_index, part.mesh.indices, part.mesh.rest.data(), n, 0,
                              {.smoothing = Smoothing::vertex_index}));
  WeightScratch scratch(by_point, 1), scratch_index(by_index, 1);
  compute_weights(out.by_point, {}, by_point, out.deformed.data(), 0, {}, scratch);
  compute_weights(out.by_index, {}, by_index, out.deformed.data(), 0, {}, scratch_index);
  std::vector<uint32_t> per_point(by_point.point_count(), 0);
  for (uint32_t p : by_point.point_ids()) ++per_point[p];
  out.on_seam.resize(n);
  for (size_t v = 0; v < n; ++v) out.on_seam[v] = per_point[by_point.point_ids()[v]] > 1;
  return out;
}

// A close-up of the sleeve's UV seam where the talk's artefact is largest in `w` (seam_weights): the
// seam vertex whose vertex-index weight differs most from its angle weight, seen from the scene
// camera's direction at `fraction` of its distance.
gl::Camera seam_camera(const Scene& s, const SeamWeights& w, float fraction) {
  size_t best = 0;
  for (size_t v = 0; v < w.by_point.size(); ++v)
    if (w.on_seam[v] &&
        std::fabs(w.by_index[v] - w.by_point[v]) > std::fabs(w.by_index[best] - w.by_point[best]))
      best = v;
  const io::Mat4 m = gl::display_transform(s.character, s.character.parts.at(0), w.pose);
  gl::Camera c = s.camera;
  const float* p = &w.deformed[3 * best];
  for (int k = 0; k < 3; ++k) {
    c.target[k] = m[size_t(k)] * p[0] + m[size_t(4 + k)] * p[1] + m[size_t(8 + k)] * p[2] + m[size_t(12 + k)];
    c.eye[k] = c.target[k] + (s.camera.eye[k] - s.camera.target[k]) * fraction;
  }
  c.near_plane *= fraction;
  return c;
}

// The tear the talk warns of, as a field to draw with the weights view: (vertex-index weight - angle
// weight) x `scale`, clamped to [-1, 1]. Zero wherever a vertex's point is not split; non-zero along
// the UV seam, where each side of the seam averages only its own faces.
std::vector<float> seam_tear(const SeamWeights& w, float scale) {
  std::vector<float> out(w.by_point.size());
  for (size_t v = 0; v < out.size(); ++v)
    out[v] = std::clamp((w.by_index[v] - w.by_point[v]) * scale, -1.0f, 1.0f);
  return out;
}

void render(gl::Renderer& renderer, Scene& s, float time, const Look& look, gl::RenderTarget& target,
            std::vector<uint8_t>& rgba, const gl::Camera* camera = nullptr) {
  io::Pose pose;
  io::evaluate_pose(s.character.scene, look.animation >= 0 ? look.animation : s.animation, time, pose);
  s.gpu.set_pose(s.character, pose);
  // The demo's looks run options on the compute path only, so a refusal is a bug in a look: said,
  // and the frame keeps the weights it had (the demo's tests check every panel's weights).
  if (Status refused = s.gpu.update_weights(renderer, {.path = look.path,
                                                       .gain_stretch = s.character.gain_stretch,
                                                       .gain_compress = s.character.gain_compress,
                                                       .strain = look.strain});
      !refused)
    std::fprintf(stderr, "wrinkles demo: %s\n", refused.message.c_str());
  if (look.vertex_weights) {  // the host's way in: the mesh's weights buffer (immutable storage), copied
                              // into from a buffer of ours before the draw reads it
    const GLsizeiptr bytes = GLsizeiptr(look.vertex_weights->size() * sizeof(float));
    GLuint staging = 0;
    glCreateBuffers(1, &staging);
    glNamedBufferStorage(staging, bytes, look.vertex_weights->data(), 0);
    glCopyNamedBufferSubData(staging, s.gpu.parts[0]->mesh.vertex_weights_buffer(), 0, 0, bytes);
    glDeleteBuffers(1, &staging);
  }
  gl::Material m = s.gpu.material(s.character, pose, time);
  m.animated = look.animated;
  if (look.only_channel >= 0) {  // the shown channel on the compress / stretch maps (what the weights view
                                 // shows), the other's on map 7, flat and never shown
    const bool u = look.only_channel == 0;
    m.compress_u_map = u ? m.compress_map : WR_MAX_MAPS - 1,
    m.stretch_u_map = u ? m.stretch_map : WR_MAX_MAPS - 1;
    m.compress_v_map = u ? WR_MAX_MAPS - 1 : m.compress_map,
    m.stretch_v_map = u ? WR_MAX_MAPS - 1 : m.stretch_map;
  }
  m.dynamic = look.dynamic && s.character.dynamic;
  gl::DrawDesc desc;
  desc.view = look.view;
  desc.camera = camera ? *camera : s.camera;
  s.gpu.draw(renderer, s.character, m, desc, target);
  target.read_rgba8(rgba);
}

struct DemoOptions {
  std::string out = "wrinkles-demo";
  uint32_t width = 640, height = 360, frames = 0;  // 0: 24 a second of each scene
};

// The command line into `o`: -1 to go on, else the exit code.
int parse_demo(int argc, char** argv, DemoOptions& o) {
  CommandLine cl(demo_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  for (const auto& [a, value] : cl.options()) {
    const char* v = value.c_str();
    if (a == "--out")
      o.out = v;
    else if (a == "--size") {
      if (!size_option("demo", v, o.width, o.height)) return 2;
    } else if (a == "--frames") {
      float f;
      if (!parse_float(v, f) || f < 1 || f > 10000 || f != float(int(f)))
        return fail("--frames must be a whole number in [1, 10000], got '" + std::string(v) + "'", 2);
      o.frames = uint32_t(f);
    } else
      return fail("unknown option '" + a + "' (try --help)", 2);
  }
  while (o.out.size() > 1 && o.out.back() == '/') o.out.pop_back();
  return -1;
}

int interrupted(const Created& created) {
  std::fprintf(stderr, "wrinkles demo: interrupted; removed the %zu files it had written; %s is unchanged\n",
               created.files.size(), g_target.c_str());
  return 130;
}

// The staging folder of a run: DIR's sibling "DIR.wrinkles-tmp-PID". Staging folders of runs that
// are gone (killed) are removed first: they are this command's own.
std::string staging_folder(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const std::string prefix = t.filename().string() + ".wrinkles-tmp-";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
    if (kill(pid_t(std::stol(pid)), 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
  return (parent / (prefix + std::to_string(getpid()))).string();
}

// Moves the finished run from `staging` into `target`: each top-level entry replaces the one of the
// same name (the old one is renamed aside first and removed after); anything else in DIR stays.
std::string commit_staging(const std::string& staging, const std::string& target) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(target, ec)) {
    fs::rename(staging, target, ec);
    return ec ? target + ": cannot move the result in (" + ec.message() + ")" : "";
  }
  std::vector<fs::path> old;
  for (const auto& e : fs::directory_iterator(staging, ec)) {
    const fs::path into = fs::path(target) / e.path().filename();
    if (fs::exists(fs::symlink_status(into, ec))) {
      const fs::path aside = fs::path(target) / ("." + e.path().filename().string() + ".wrinkles-old-" +
                                                 std::to_string(getpid()));
      fs::rename(into, aside, ec);
      if (ec) return into.string() + ": cannot replace it (" + ec.message() + ")";
      old.push_back(aside);
    }
    fs::rename(e.path(), into, ec);
    if (ec) return into.string() + ": cannot move the result in (" + ec.message() + ")";
  }
  for (const fs::path& p : old) fs::remove_all(p, ec);
  fs::remove_all(staging, ec);
  return "";
}

// One animation's frames, rendered to DIR/NAME/frame_NNNN.png.
struct Sequence {
  const char* name;
  Scene* scene;
  std::vector<float> times;
  float duration;
};

// Every frame of every sequence; -1 to go on, else the exit code.
int write_sequences(const DemoOptions& o, gl::Renderer& renderer, std::vector<Sequence>& sequences,
                    Created& created) {
  gl::RenderTarget target;
  if (Status error = target.create(o.width, o.height, 4); !error) return fail(error.message);
  std::vector<uint8_t> rgba;
  for (const Sequence& seq : sequences) {
    for (size_t f = 0; f < seq.times.size(); ++f) {
      if (stop_requested()) return interrupted(created);
      render(renderer, *seq.scene, seq.times[f], {}, target, rgba);
      char name[64];
      std::snprintf(name, sizeof name, "/%s/frame_%04zu.png", seq.name, f);
      const std::string path = o.out + name;
      if (Status e = io::write_png(path, {rgba.data(), o.width, o.height, 4, 8, 0}); !e)
        return fail(e.message);
      created.files.push_back(path);
      if ((f + 1) % 12 == 0 || f + 1 == seq.times.size()) {
        std::printf("  %s: %zu/%zu frames\n", seq.name, f + 1, seq.times.size());
        std::fflush(stdout);
      }
    }
  }
  return -1;
}

// A panel of the contact sheet: a scene at a time, seen one way, under a label.
struct Panel {
  Scene* scene;
  float time;
  Look look;
  Smoothing smoothing;
  const char* label;
  const gl::Camera* camera = nullptr;  // the scene's when null
};

// The contact sheet's canvas and what it draws with.
struct Sheet {
  uint32_t pw, ph, band = 26, columns, title = 34, w, h;
  std::vector<uint8_t> rgba;
  Font font;
  Sheet(uint32_t panel_w, uint32_t panel_h, uint32_t columns_ = 6, uint32_t rows = 2)
      : pw(panel_w), ph(panel_h), columns(columns_), w(columns * pw), h(title + rows * (band + ph)) {
    rgba.assign(size_t(w) * h * 4, 0);
    for (size_t i = 0; i < rgba.size(); i += 4) {
      rgba[i] = 24;
      rgba[i + 1] = 26;
      rgba[i + 2] = 30;
      rgba[i + 3] = 255;
    }
  }
};

constexpr uint8_t kSheetGrey[3] = {150, 155, 160};

// A seam close-up (iw x ih) framed in grey, pasted with its top-left at (ix, iy), with its caption.
void paste_inset(Sheet& sheet, const std::vector<uint8_t>& inset, uint32_t ix, uint32_t iy, uint32_t iw,
                 uint32_t ih) {
  for (uint32_t y = 0; y < ih + 2; ++y)
    for (uint32_t x = 0; x < iw + 2; ++x) {
      uint8_t* d = &sheet.rgba[(size_t(iy + y - 1) * sheet.w + (ix + x - 1)) * 4];
      const bool edge = y == 0 || x == 0 || y == ih + 1 || x == iw + 1;
      const uint8_t* src = edge ? kSheetGrey : &inset[(size_t(y - 1) * iw + (x - 1)) * 4];
      d[0] = src[0];
      d[1] = src[1];
      d[2] = src[2];
      d[3] = 255;
    }
  // The caption on its own dark strip, readable whatever the weights under it.
  for (uint32_t y = 0; y < std::min(17u, ih); ++y)
    for (uint32_t x = 0; x < iw; ++x) {
      uint8_t* d = &sheet.rgba[(size_t(iy + y) * sheet.w + (ix + x)) * 4];
      d[0] = 24;
      d[1] = 26;
      d[2] = 30;
    }
  const uint8_t white[3] = {235, 235, 235};
  sheet.font.draw(sheet.rgba, sheet.w, sheet.h, int(ix) + 4, int(iy) + 13, "at the UV seam, 4x", 12, white);
}

// The contact sheet: the same sleeve frame (full bend) by each technique, and the face's
// expressions. Panels are half the frame size, each under a label. -1 to go on, else the exit code.
int contact_sheet(const DemoOptions& o, gl::Renderer& renderer, const DemoAssets& assets, Scene& sleeve,
                  Scene& face, Created& created, uint32_t& sheet_w, uint32_t& sheet_h) {
  Sheet sheet(std::max(64u, o.width / 2), std::max(48u, o.height / 2), 7, 2);
  if (std::string e = sheet.font.load(default_font_path()); !e.empty())
    std::fprintf(stderr, "wrinkles demo: warning: %s; no labels\n", e.c_str());
  const uint8_t white[3] = {235, 235, 235};
  sheet.font.draw(
      sheet.rgba, sheet.w, sheet.h, 10, 24,
      "wrinkles: Real-Time Wrinkles (Oat, SIGGRAPH 2007) - top: dynamic wrinkles on a bending sleeve; bottom: animated wrinkles on a face",
      17, white);
  gl::RenderTarget panel_target, inset_target;
  if (Status error = panel_target.create(sheet.pw, sheet.ph, 4); !error) return fail(error.message);
  // Seam close-ups in the corner of the sleeve's shaded panels, so the seam artefacts read at a glance.
  const uint32_t iw = std::max(16u, sheet.pw * 2 / 5), ih = std::max(16u, sheet.ph * 2 / 5);
  if (Status error = inset_target.create(iw, ih, 4); !error) return fail(error.message);
  const SeamWeights at_seam = seam_weights(sleeve, assets.sleeve_full_bend);
  const gl::Camera seam = seam_camera(sleeve, at_seam, 0.25f);
  // The tear itself, larger: vertex-index minus angle, 50 times, around the same seam vertex.
  const gl::Camera seam_wide = seam_camera(sleeve, at_seam, 0.3f);
  const std::vector<float> tear = seam_tear(at_seam, 50.0f);
  std::vector<uint8_t> rgba, inset;
  const float bend = assets.sleeve_full_bend;
  const Panel panels[] = {
      {&sleeve, bend, {.animated = false, .dynamic = false}, Smoothing::angle, "no wrinkles"},
      {&sleeve, bend, {.animated = false}, Smoothing::none, "dynamic: none (faceted)"},
      {&sleeve, bend, {.animated = false}, Smoothing::vertex_index, "dynamic: vertex-index (seam)"},
      {&sleeve, bend, {.animated = false}, Smoothing::angle, "dynamic: angle (point ids)"},
      {&sleeve,
       bend,
       {.path = gl::WeightPath::texture, .animated = false},
       Smoothing::angle,
       "texture smoothing (seam)"},
      {&sleeve, bend, {.view = gl::View::weights}, Smoothing::angle, "weights: blue stretch, red compress"},
      {&sleeve,
       bend,
       {.view = gl::View::weights, .vertex_weights = &tear},
       Smoothing::angle,
       "the seam's tear: vertex-index - angle, x50",
       &seam_wide},
      {&face, 0.0f, {.animated = false, .dynamic = false}, Smoothing::angle, "no wrinkles"},
      {&face, assets.face_surprise, {}, Smoothing::angle, "animated: surprise (stretch)"},
      {&face, assets.face_smile, {}, Smoothing::angle, "animated: smile (compress, squint)"},
      {&face, assets.face_lemon, {}, Smoothing::angle, "animated: lemon face (compress, squint)"},
      {&face,
       assets.face_lemon,
       {.view = gl::View::masks},
       Smoothing::angle,
       "region masks (5, two textures)"},
      {&face,
       assets.face_lemon,
       {.view = gl::View::color},
       Smoothing::angle,
       "colour layer: flushed where it compresses"},
      {&face, assets.face_lemon, {.view = gl::View::weights}, Smoothing::angle, "weights at lemon face"},
  };
  for (size_t p = 0; p < std::size(panels); ++p) {
    if (stop_requested()) return interrupted(created);
    const Panel& panel = panels[p];
    Scene& s = *panel.scene;
    if (s.gpu.parts[0]->topology.smoothing() != panel.smoothing)
      if (Status error = s.gpu.upload(s.character, panel.smoothing); !error) return fail(error.message);
    render(renderer, s, panel.time, panel.look, panel_target, rgba, panel.camera);
    const uint32_t x0 = uint32_t(p % sheet.columns) * sheet.pw,
                   y0 = sheet.title + uint32_t(p / sheet.columns) * (sheet.band + sheet.ph);
    sheet.font.draw(sheet.rgba, sheet.w, sheet.h, int(x0) + 8, int(y0) + 18, panel.label, 15, kSheetGrey);
    for (uint32_t y = 0; y < sheet.ph; ++y)
      std::memcpy(&sheet.rgba[(size_t(y0 + sheet.band + y) * sheet.w + x0) * 4],
                  &rgba[size_t(y) * sheet.pw * 4], size_t(sheet.pw) * 4);
    if (panel.scene == &sleeve && panel.look.view == gl::View::shaded && panel.look.dynamic &&
        !panel.camera) {
      // The weights there, by this panel's technique: smooth across the seam, or broken at it.
      Look close = panel.look;
      close.view = gl::View::weights;
      render(renderer, s, panel.time, close, inset_target, inset, &seam);
      paste_inset(sheet, inset, x0 + sheet.pw - iw - 6, y0 + sheet.band + sheet.ph - ih - 6, iw, ih);
    }
  }
  const std::string sheet_path = o.out + "/contact-sheet.png";
  if (Status e = io::write_png(sheet_path, {sheet.rgba.data(), sheet.w, sheet.h, 4, 8, 0}); !e)
    return fail(e.message);
  created.files.push_back(sheet_path);
  sheet_w = sheet.w;
  sheet_h = sheet.h;
  return -1;
}

// The weight along the sleeve's inner elbow at `time` for the talk's measure and each option, computed
// with the CPU core on the scene's own mesh and pose (the GPU's compute path gives the same values).
Plot elbow_plot(const Scene& sleeve, float time) {
  const io::CharacterPart& part = sleeve.character.parts.at(0);
  io::Pose pose;
  io::evaluate_pose(sleeve.character.scene, sleeve.animation, time, pose);
  std::vector<std::vector<float>> per_primitive;
  io::deform_instance(sleeve.character.scene, part.node, pose, per_primitive);
  std::vector<float> deformed;
  io::concatenate(per_primitive, deformed);
  const std::vector<StrainOptions> options = {
      {}, {.measure = Measure::edge}, {.iterations = 1}, {.iterations = 4}, {.power = 0.5f}};
  const Profile profile = inner_elbow_profile(part.mesh.rest, part.mesh.indices, deformed, options);
  Plot plot;
  plot.title = "weight along the inner elbow:";
  plot.x_label = "position along the sleeve (m)";
  plot.y_label = "weight";
  plot.xs = profile.xs;
  const char* names[] = {"area", "edge", "area, 1 iteration", "area, 4 iterations", "area, power 0.5"};
  const uint8_t colours[][3] = {{200, 40, 40}, {40, 110, 200}, {230, 150, 30}, {40, 160, 90}, {140, 60, 170}};
  for (size_t k = 0; k < profile.ys.size(); ++k)
    plot.curves.push_back({profile.ys[k], {colours[k][0], colours[k][1], colours[k][2]}, names[k]});
  plot.x_min = 0.3f;
  plot.x_max = 0.7f;
  plot.y_min = -0.4f;
  plot.y_max = 1.0f;
  plot.x_ticks = {0.3f, 0.4f, 0.5f, 0.6f, 0.7f};
  plot.y_ticks = {0.0f, 0.5f, 1.0f};
  return plot;
}

// The second contact sheet, beyond the talk: the sleeve's weights at full bend by measure,
// iterations and power, and a plot of temporal smoothing on a jittery bend. -1 to go on, else the
// exit code.
int strain_sheet(const DemoOptions& o, gl::Renderer& renderer, const DemoAssets& assets, Scene& sleeve,
                 Created& created) {
  Sheet sheet(std::max(64u, o.width / 2), std::max(48u, o.height / 2), 6, 2);
  if (std::string e = sheet.font.load(default_font_path()); !e.empty())
    std::fprintf(stderr, "wrinkles demo: warning: %s; no labels\n", e.c_str());
  const uint8_t white[3] = {235, 235, 235};
  sheet.font.draw(sheet.rgba, sheet.w, sheet.h, 10, 24,
                  "beyond the talk: the sleeve's weights at full bend; temporal smoothing", 17, white);
  if (sleeve.gpu.parts[0]->topology.smoothing() != Smoothing::angle)
    if (Status error = sleeve.gpu.upload(sleeve.character, Smoothing::angle); !error)
      return fail(error.message);
  for (Measure m : {Measure::edge, Measure::directional})
    if (Status e = sleeve.gpu.ensure_strain(sleeve.character, m); !e) return fail(e.message);
  gl::RenderTarget target;
  if (Status error = target.create(sheet.pw, sheet.ph, 4); !error) return fail(error.message);
  // Slots of the 6 x 2 grid: renders, then on the second row the inner elbow's profile by option (two
  // slots wide: the options' differences are small shifts of one curve, which a plot shows and
  // side-by-side heat maps at the rig's gains do not), and the temporal plot.
  enum class Kind : uint8_t { render, profile, temporal };
  const struct {
    Kind kind;
    StrainOptions strain;
    int only_channel;
    gl::View view;
    int animation;  // 1: the twist
    const char* label;
    uint32_t span = 1;
  } panels[] = {
      {Kind::render, {}, -1, gl::View::weights, -1, "area (the talk): 1 - A'/A"},
      {Kind::render, {.measure = Measure::edge}, -1, gl::View::weights, -1, "edge: 1 - l'/l"},
      {Kind::render,
       {.measure = Measure::directional},
       0,
       gl::View::weights,
       -1,
       "directional s_u (around the arm)"},
      {Kind::render,
       {.measure = Measure::directional},
       1,
       gl::View::weights,
       -1,
       "directional s_v (along the arm)"},
      {Kind::render, {}, -1, gl::View::shaded, -1, "area: the compress map's folds"},
      {Kind::render,
       {.measure = Measure::directional},
       -1,
       gl::View::shaded,
       -1,
       "directional bend: rings (compress_v)"},
      {Kind::profile, {}, -1, gl::View::weights, -1, "the inner elbow at full bend, by option (gains 1)", 2},
      {Kind::render, {.power = 0.5f}, -1, gl::View::weights, -1, "area, power 0.5"},
      {Kind::render, {.measure = Measure::directional}, 0, gl::View::weights, 1, "twist: directional s_u"},
      {Kind::render,
       {.measure = Measure::directional},
       -1,
       gl::View::shaded,
       1,
       "twist: lengthwise folds (compress_u)"},
      {Kind::temporal, {}, -1, gl::View::weights, -1, "temporal: attack 0.08 s, release 0.25 s"}};
  // The twist stands straight: framed on its own pose (the scene's camera frames the bend).
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  io::Pose twisted;
  io::evaluate_pose(sleeve.character.scene, 1, assets.sleeve_full_bend, twisted);
  gl::expand_bounds(sleeve.character, twisted, lo, hi);
  const gl::Camera twist_camera = gl::frame_box(lo, hi, 25, 10, 28);
  std::vector<uint8_t> rgba;
  uint32_t slot = 0;
  for (const auto& panel : panels) {
    if (stop_requested()) return interrupted(created);
    const uint32_t x0 = (slot % sheet.columns) * sheet.pw,
                   y0 = sheet.title + (slot / sheet.columns) * (sheet.band + sheet.ph);
    const uint32_t pw = sheet.pw * panel.span;
    slot += panel.span;
    if (panel.kind == Kind::render) {
      render(renderer, sleeve, assets.sleeve_full_bend,
             {.view = panel.view,
              .animated = false,
              .strain = panel.strain,
              .only_channel = panel.only_channel,
              .animation = panel.animation},
             target, rgba, panel.animation == 1 ? &twist_camera : nullptr);
    } else if (panel.kind == Kind::temporal) {  // the plots, drawn on the CPU
      rgba.assign(size_t(pw) * sheet.ph * 4, 0);
      draw_series(rgba, pw, sheet.ph, jittery_elbow_series(0.08f, 0.25f), sheet.font);
    } else {
      rgba.assign(size_t(pw) * sheet.ph * 4, 0);
      draw_plot(rgba, pw, sheet.ph, elbow_plot(sleeve, assets.sleeve_full_bend), sheet.font);
    }
    sheet.font.draw(sheet.rgba, sheet.w, sheet.h, int(x0) + 8, int(y0) + 18, panel.label, 15, kSheetGrey);
    for (uint32_t y = 0; y < sheet.ph; ++y)
      std::memcpy(&sheet.rgba[(size_t(y0 + sheet.band + y) * sheet.w + x0) * 4], &rgba[size_t(y) * pw * 4],
                  size_t(pw) * 4);
  }
  const std::string path = o.out + "/beyond-the-talk.png";
  if (Status e = io::write_png(path, {sheet.rgba.data(), sheet.w, sheet.h, 4, 8, 0}); !e)
    return fail(e.message);
  created.files.push_back(path);
  return -1;
}

// MP4s when ffmpeg is there (written beside, renamed into place); -1 to go on, else the exit code.
int make_videos(const DemoOptions& o, const std::vector<Sequence>& sequences, Created& created,
                std::vector<std::string>& videos) {
  const std::string ffmpeg = find_in_path("ffmpeg");
  if (ffmpeg.empty()) return -1;
  for (const Sequence& seq : sequences) {
    if (stop_requested()) return interrupted(created);
    const std::string video = o.out + "/" + seq.name + ".mp4",
                      partial = o.out + "/." + seq.name + ".partial.mp4";
    created.files.push_back(partial);
    const std::string fps = std::to_string(double(seq.times.size()) / double(seq.duration));
    const int code =
        run_program({ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", fps, "-i",
                     o.out + "/" + seq.name + "/frame_%04d.png", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                     "-pix_fmt", "yuv420p", "-f", "mp4", partial});
    if (stop_requested()) return interrupted(created);
    if (code != 0 || std::rename(partial.c_str(), video.c_str()) != 0) {
      std::remove(partial.c_str());
      std::fprintf(stderr,
                   "wrinkles demo: warning: ffmpeg could not make %s (exit %d); the PNG frames are there\n",
                   video.c_str(), code);
      continue;
    }
    created.files.back() = video;
    videos.push_back(video);
  }
  return -1;
}

// `count` frame times spread over `duration` seconds.
std::vector<float> frame_times(uint32_t count, float duration) {
  std::vector<float> times;
  for (uint32_t f = 0; f < count; ++f) times.push_back(duration * float(f) / float(count));
  return times;
}

}  // namespace

const CommandSpec& demo_command() {
  static const CommandSpec spec{
      "demo", "the whole talk on two built-in scenes: frames, videos, contact sheets",
      kUsage, {"--out", "--size", "--frames"},
      {},     false};
  return spec;
}

int demo(int argc, char** argv) {
  DemoOptions o;
  if (const int r = parse_demo(argc, argv, o); r >= 0) return r;
  poll_stop_requests();
  const std::string target = o.out;
  {
    struct stat st;
    if (stat(target.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
      return fail(target + ": exists and is not a folder");
  }
  o.out = staging_folder(target);
  struct Staging {  // removed on every exit but success (Created removes what it tracks first)
    std::string path;
    bool committed = false;
    ~Staging() {
      std::error_code ec;
      if (!committed) std::filesystem::remove_all(path, ec);
    }
  } staging{o.out};
  Created created;
  if (std::string e = make_folder(o.out, created); !e.empty())
    return report("demo", target + ": cannot create the folder (" + std::strerror(errno) + ")", 1);
  g_target = target;
  std::printf("wrinkles demo: writing into %s/\n", target.c_str());
  std::fflush(stdout);
  for (const std::string& f : {o.out + "/assets", o.out + "/sleeve", o.out + "/face"})
    if (std::string e = make_folder(f, created); !e.empty()) return fail(e);
  DemoAssets assets;
  if (std::string e = write_demo_assets(o.out + "/assets", assets, created.files); !e.empty()) return fail(e);
  std::printf("  scenes written to %s/assets (glTF, PNG maps and masks, rig files)\n", target.c_str());
  std::fflush(stdout);

  Status error;
  std::unique_ptr<gl::Context> context = gl::Context::create_headless(error, {.debug = false});
  if (!context) return fail("no GPU context: " + error.message);
  gl::Renderer renderer;
  if (error = renderer.init(); !error) return fail(error.message);
  const uint32_t sleeve_frames = o.frames ? o.frames : uint32_t(std::lround(assets.sleeve_duration * 24.0f));
  const uint32_t face_frames = o.frames ? o.frames : uint32_t(std::lround(assets.face_duration * 24.0f));
  Scene sleeve, face;
  // The sleeve from the side where the UV seam runs (45 degrees round from -Z), its elbow in profile.
  if (error =
          load_scene(assets.sleeve_rig, Smoothing::angle, 115, 20, 1.5f, {assets.sleeve_full_bend}, sleeve);
      !error)
    return fail(error.message);
  // The face from the front.
  if (error = load_scene(assets.face_rig, Smoothing::angle, 0, 5, 1.5f, {0.0f}, face); !error)
    return fail(error.message);
  std::vector<Sequence> sequences = {
      {"sleeve", &sleeve, frame_times(sleeve_frames, assets.sleeve_duration), assets.sleeve_duration},
      {"face", &face, frame_times(face_frames, assets.face_duration), assets.face_duration}};
  if (const int r = write_sequences(o, renderer, sequences, created); r >= 0) return r;
  uint32_t sheet_w = 0, sheet_h = 0;
  if (const int r = contact_sheet(o, renderer, assets, sleeve, face, created, sheet_w, sheet_h); r >= 0)
    return r;
  std::printf("  contact sheet: %ux%u\n", sheet_w, sheet_h);
  if (const int r = strain_sheet(o, renderer, assets, sleeve, created); r >= 0) return r;
  std::printf("  beyond the talk: %s/beyond-the-talk.png\n", target.c_str());
  std::vector<std::string> videos;
  if (const int r = make_videos(o, sequences, created, videos); r >= 0) return r;
  if (!context->check_errors("the demo")) return fail("the GL reported errors while rendering");
  if (stop_requested()) return interrupted(created);
  if (std::string e = commit_staging(o.out, target); !e.empty()) return fail(e);
  created.keep = staging.committed = true;
  g_target.clear();
  o.out = target;
  std::printf("wrinkles demo: done (%s)\n", context->renderer().c_str());
  std::printf("  %s/contact-sheet.png   the techniques side by side\n", o.out.c_str());
  std::printf("  %s/sleeve/, %s/face/   %u and %u frames, %ux%u\n", o.out.c_str(), o.out.c_str(),
              sleeve_frames, face_frames, o.width, o.height);
  for (const std::string& v : videos)  // staged under the run's folder, now in the target
    std::printf("  %s/%s\n", o.out.c_str(), std::filesystem::path(v).filename().c_str());
  if (videos.empty()) std::printf("  (no MP4: install ffmpeg for videos)\n");
  std::printf("  %s/assets/             sleeve.rig.json, face.rig.json and their glTF and PNG files;\n",
              o.out.c_str());
  std::printf(
      "                         e.g. %s render %s/assets/face.rig.json --time 3 --yaw 0 --out lemon.png\n",
      g_program, o.out.c_str());
  return 0;
}

}  // namespace wr::tools
