// `wrinkles view [FILE.glb|RIG.json]`: an artist drives the wrinkles with sliders ("think of a
// weight like a slider", the talk). A GLFW window shows the character through the same gl::Renderer
// as `wrinkles render`; a Dear ImGui panel holds the timeline, a signed slider per region (it
// overrides the animation while held; "key" stores its value in the rig's curve at the current time),
// the wrinkle settings, the debug views and the frame times. The rig can be saved back (atomically,
// with RIG.json.bak). Files dropped on the window load; a file that fails keeps what was shown and
// puts the error in the panel.
//
// Scripted mode, for tests and pipelines: --set NAME=VALUE (repeatable), --time T, --drop FILE
// (loaded after the start, as a drop would be), --screenshot OUT.png (the 3D view, without the
// panel), --key (the --set values become keys at --time, as the panel's "key" buttons do), --save
// (the panel's "Save rig"), --exit (after the first frame).
#include "viewer.h"

#include <numbers>
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "demo_scenes.h"
#include "interrupt.h"
#include "character_gpu.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/gl/window.h"
#include "character.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/png.h"

namespace wr::viewer {
namespace {

int fail(const std::string& message, int code = 1) { return tools::report("view", message, code); }

struct Scene {
  std::string name, path;
  io::Character character;
  gl::CharacterGpu gpu;
  int animation = -1;
  float duration = 1.0f;
  float origin0[3] = {0, 0, 0};  // character_origin at time 0 (what "follow" measures from)
};

// Where the character stands at `pose`: its first part's display origin (for a skinned part the
// anchor joint's position now, for a morph-only or static one its node's), what "follow" tracks.
void character_origin(const io::Character& c, const io::Pose& pose, float out[3]) {
  out[0] = out[1] = out[2] = 0;
  if (c.parts.empty()) return;
  const io::Mat4 m = gl::display_transform(c, c.parts[0], pose);
  for (int k = 0; k < 3; ++k) out[k] = m[size_t(12 + k)];
}

// The folder (in the current one) that "Save rig" copies the built-in scenes to: they live in a
// temporary folder that goes when the viewer exits, so the keyed work is saved where it stays.
constexpr const char* kSavedScenes = "wrinkles-view-scenes";

// Where "Save rig" writes scene `s`'s rig: its own file; for a built-in scene, the same name in
// ./wrinkles-view-scenes/, which gets a copy of the scenes' files on the first save (files already
// there are kept). `s.path` then names the copy, so later saves go there too.
Status saved_rig_path(const std::string& temp, Scene& s) {
  namespace fs = std::filesystem;
  if (temp.empty() || fs::path(s.path).parent_path() != fs::path(temp)) return {};
  std::error_code ec;
  fs::create_directories(kSavedScenes, ec);
  if (ec)
    return Status::failure(Result::io_error,
                           std::string(kSavedScenes) + ": cannot create the folder (" + ec.message() + ")");
  fs::copy(temp, kSavedScenes, fs::copy_options::recursive | fs::copy_options::skip_existing, ec);
  if (ec)
    return Status::failure(Result::io_error, std::string(kSavedScenes) + ": cannot copy the scenes there (" +
                                                 ec.message() + ")");
  s.path = (fs::path(kSavedScenes) / fs::path(s.path).filename()).string();
  return {};
}

Status load_scene(const std::string& path, Smoothing* smoothing_override, Scene& s,
                  const std::vector<std::string>& nodes = {}, bool generic_maps = true) {
  std::vector<std::string> warnings;
  if (Status e = io::load_character(path, s.character, warnings, nodes); !e) return e;
  if (generic_maps) io::add_generic_maps(s.character);
  for (const std::string& w : warnings) std::fprintf(stderr, "wrinkles view: warning: %s\n", w.c_str());
  s.path = path;
  s.name = std::filesystem::path(path).filename().string();
  s.animation = s.character.scene.animations.empty() ? -1 : 0;
  s.duration = std::max({s.animation >= 0 ? s.character.scene.animations[0].duration : 0.0f,
                         s.character.has_rig ? io::last_key_time(s.character.rig) : 0.0f,
                         s.character.take.duration()});
  if (s.duration <= 0) s.duration = 1.0f;
  if (Status e = s.gpu.upload(s.character, smoothing_override ? *smoothing_override : s.character.smoothing);
      !e)
    return e;
  io::Pose pose;
  io::character_pose(s.character, s.animation, 0, pose);
  character_origin(s.character, pose, s.origin0);
  return {};
}

struct Orbit {
  float yaw = 35, pitch = 10, distance = 1, target[3] = {0, 0, 0};  // render's default direction
  float follow[3] = {0, 0, 0};  // "follow": how far the character has moved since time 0
  // Frames a box from the current direction, as `render` frames its pose (gl::frame_box).
  void frame(const float lo[3], const float hi[3]) {
    const gl::Camera c = gl::frame_box(lo, hi, yaw, pitch);
    for (int k = 0; k < 3; ++k) target[k] = c.target[k];
    distance = std::sqrt((c.eye[0] - c.target[0]) * (c.eye[0] - c.target[0]) +
                         (c.eye[1] - c.target[1]) * (c.eye[1] - c.target[1]) +
                         (c.eye[2] - c.target[2]) * (c.eye[2] - c.target[2]));
  }
  gl::Camera camera() const {
    gl::Camera c;
    float dir[3];
    gl::orbit_direction(yaw, pitch, dir);
    for (int k = 0; k < 3; ++k) {
      c.target[k] = target[k] + follow[k];
      c.eye[k] = c.target[k] + distance * dir[k];
    }
    c.near_plane = distance * 0.01f;
    c.far_plane = distance * 20;
    return c;
  }
  // Screen-space right and up vectors, for panning.
  void axes(float right[3], float up[3]) const {
    const float y = yaw * std::numbers::pi_v<float> / 180, p = pitch * std::numbers::pi_v<float> / 180;
    right[0] = std::cos(y);
    right[1] = 0;
    right[2] = -std::sin(y);
    up[0] = -std::sin(y) * std::sin(p);
    up[1] = std::cos(p);
    up[2] = -std::cos(y) * std::sin(p);
  }
};

struct Settings {
  bool animated = true, dynamic = true;
  Smoothing smoothing = Smoothing::angle;
  gl::WeightPath path = gl::WeightPath::compute;
  gl::View view = gl::View::shaded;
  Blend blend = Blend::whiteout;
  float gain_stretch = 1, gain_compress = 1;
  io::BiasSource bias = io::BiasSource::attribute;
  bool layers = true;    // the rig's colour and occlusion layers
  bool follow = false;   // the camera moves with the character (a walk, a run)
  StrainOptions strain;  // Beyond the talk (the compute path)
};

// Sliders per region: the signed form has one (-1 .. 1), a `maps` rig one per map (0 .. 1).
size_t sliders_per_region(const io::Rig& rig) { return rig.signed_form ? 1 : rig.maps.size(); }

// What a slider is called: the region's name, or REGION.MAP (the --set key).
std::string slider_name(const io::Rig& rig, size_t r, size_t j) {
  return rig.signed_form ? rig.regions[r].name : rig.regions[r].name + "." + rig.maps[j].name;
}

// The weight source behind a slider.
io::WeightSource& slider_source(io::Rig& rig, size_t r, size_t j) {
  return rig.signed_form ? rig.regions[r].weight : rig.regions[r].map_weights[j];
}

// A combo box of an enum's values in table order, labelled by its one name table (names.h).
template <NamedEnum E>
bool enum_combo(const char* label, E& value) {
  const auto table = name_table(E{});
  const char* labels[16];
  int index = 0;
  for (size_t i = 0; i < table.size() && i < 16; ++i) {
    labels[i] = table[i].name;
    if (table[i].value == value) index = int(i);
  }
  if (!ImGui::Combo(label, &index, labels, int(std::min<size_t>(table.size(), 16)))) return false;
  value = table[size_t(index)].value;
  return true;
}

// Keys closer than half a frame (at 24 fps, Blender's default) to an existing key replace it.
constexpr float kKeySnap = 0.5f / 24.0f;

class App {
 public:
  std::vector<std::unique_ptr<Scene>> scenes;  // built-in: two; else one
  size_t current = 0;
  float time = 0;
  bool playing = true;
  float last_weights_time = -1;  // the time of the last weights (temporal smoothing's dt); -1: none yet
  bool generic_maps = true;      // --no-generic-maps: false (for dropped files too)
  Orbit orbit;
  Settings settings;
  std::map<std::string, float> fixed;  // --set: regions (or REGION.MAP) held at a value
  std::vector<float> slider;           // per region (and map, sliders_per_region) of the current scene
  std::vector<unsigned char> held;     // a slider the user set: it holds until keyed or the time changes
  std::vector<float> held_time;        // the time it was set at
  std::string status, error;
  std::vector<std::string> dropped;
  std::string temp;  // the temporary folder the built-in scenes were written to ("" for a file)
  double cpu_ms = 0, gpu_ms = 0;
  gl::Renderer renderer;
  std::unique_ptr<gl::RenderTarget> target;
  uint32_t target_w = 0, target_h = 0;
  float panel_right = 0;  // the panel's right edge in window pixels (0: collapsed), from the last panel()
  // Where the 3D view starts in a window `width` pixels wide: beside the panel when that leaves it
  // at least half the window, else the whole window (the panel then floats over the view).
  int view_left(int width) const {
    const int left = int(std::ceil(panel_right)) + 8;
    return panel_right > 0 && width - left >= width / 2 ? left : 0;
  }
  int screenshots = 0;

  Scene& scene() { return *scenes[current]; }

  // Each scene keeps its own camera: switching back finds it where it was; the first visit frames the
  // scene from the default direction.
  std::map<size_t, Orbit> cameras;
  void switch_scene(size_t k) {
    cameras[current] = orbit;
    current = k;
    adopt_settings();
    if (auto it = cameras.find(k); it != cameras.end()) orbit = it->second;
  }
  // R: the default direction, framed; F: framed from where the camera looks now. Framed is what
  // `render` shows at this time: the pose's bounds (with "follow", as they stand relative to where
  // the character is now, so the camera then moves with it).
  void reset_camera() {
    orbit = Orbit{};
    frame_camera();
  }
  void frame_camera() { frame_at(time); }
  void frame_at(float at) {
    const Scene& s = scene();
    io::Pose pose;
    io::character_pose(s.character, s.animation, at, pose);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    gl::expand_bounds(s.character, pose, lo, hi);
    if (lo[0] > hi[0]) return;  // nothing to frame
    if (settings.follow) {
      float now[3];
      character_origin(s.character, pose, now);
      for (int k = 0; k < 3; ++k) {
        lo[k] -= now[k] - s.origin0[k];
        hi[k] -= now[k] - s.origin0[k];
      }
    }
    orbit.frame(lo, hi);
  }

  void adopt_settings() {
    io::Character& c = scene().character;
    settings.smoothing = c.smoothing;
    settings.blend = c.blend;
    settings.gain_stretch = c.gain_stretch;
    settings.gain_compress = c.gain_compress;
    settings.dynamic = c.dynamic;
    settings.bias = c.bias;
    settings.strain = c.strain;
    last_weights_time = -1;
    const size_t regions = c.has_rig ? c.rig.regions.size() * sliders_per_region(c.rig) : 0;
    slider.assign(regions, 0.0f);
    held.assign(regions, 0);
    held_time.assign(regions, 0.0f);
    time = std::min(time, scene().duration);
    orbit = Orbit{};
    frame_camera();
  }

  // Loads a file dropped (or given with --drop): on failure the current scene stays.
  void load_dropped(const std::string& path) {
    auto s = std::make_unique<Scene>();
    const std::string e = load_scene(path, nullptr, *s, {}, generic_maps).message;
    if (!e.empty()) {
      error = e;
      std::fprintf(stderr, "wrinkles view: %s\n", e.c_str());
      return;
    }
    scenes.clear();
    scenes.push_back(std::move(s));
    current = 0;
    error.clear();
    status = "loaded " + path;
    adopt_settings();
  }

  void rebuild_mesh() {  // after a smoothing or bias change
    io::Character& c = scene().character;
    if (c.has_rig) c.rig.dynamic.bias = settings.bias;
    std::vector<std::string> warnings;
    io::rebuild_parts(c, settings.bias, warnings);
    for (const std::string& w : warnings) status = w;
    if (Status e = scene().gpu.upload(c, settings.smoothing); !e) error = e.message;
  }

  // The region weights of this frame: the rig at `time`, with held sliders and --set values on top.
  gl::Material material(const io::Pose& pose) {
    Scene& s = scene();
    io::Character& c = s.character;
    gl::Material m = s.gpu.material(c, pose, time);
    if (c.has_rig) {
      const io::SourceInputs inputs = io::source_inputs(c, pose);
      const size_t per = sliders_per_region(c.rig);
      for (size_t r = 0; r < c.rig.regions.size(); ++r)
        for (size_t j = 0; j < per; ++j) {
          const size_t at = r * per + j;
          const float lo = c.rig.signed_form ? -1.0f : 0.0f;
          if (auto it = fixed.find(slider_name(c.rig, r, j)); it != fixed.end())  // --set
            slider[at] = std::clamp(it->second, lo, 1.0f), held[at] = 1, held_time[at] = time;
          if (held[at] && held_time[at] != time)
            held[at] = 0;   // the time moved on: the animation speaks again
          if (!held[at]) {  // the rig's value (the material already has it, top-K applied)
            slider[at] = std::max(lo, io::evaluate(slider_source(c.rig, r, j), time, inputs));
            continue;
          }
          const io::Region& region = c.rig.regions[r];
          const size_t slot = c.masks.empty() ? 0 : 4 * size_t(region.mask) + region.channel;
          if (slot >= WR_MAX_REGIONS) continue;
          if (c.rig.signed_form)
            m.set_signed_weight(slot, slider[at]);
          else if (j < WR_MAX_MAPS)
            m.set_weight(slot, j, slider[at]);
        }
    }
    m.animated = settings.animated;
    m.layers = settings.layers;
    m.dynamic = settings.dynamic;
    m.blend = settings.blend;
    return m;
  }

  // The 3D view at w x h into `target`.
  void render(uint32_t w, uint32_t h) {
    if (w != target_w || h != target_h) {
      target = std::make_unique<gl::RenderTarget>();
      if (Status e = target->create(w, h, 4); !e) error = e.message;
      target_w = w;
      target_h = h;
    }
    Scene& s = scene();
    io::Pose pose;
    io::character_pose(s.character, s.animation, time, pose);
    s.gpu.set_pose(s.character, pose);
    // Temporal smoothing follows the time: dt since the last frame's weights; a jump back (a scrub, a
    // loop) starts over.
    float dt = last_weights_time >= 0 ? time - last_weights_time : 0.0f;
    if (dt < 0)
      for (auto& part : s.gpu.parts) part->mesh.reset_temporal();
    dt = std::max(dt, 0.0f);
    last_weights_time = time;
    gl::WeightSettings weights{.path = settings.path,
                               .gain_stretch = settings.gain_stretch,
                               .gain_compress = settings.gain_compress,
                               .strain = settings.strain,
                               .dt = dt};
    // Options this path cannot run: the panel says so ("shown as the plain area frame") and the
    // plain frame is what is shown.
    if (!s.gpu.update_weights(renderer, weights)) {
      weights.strain = {};
      if (Status e = s.gpu.update_weights(renderer, weights); !e) error = e.message;
    }
    // Follow: the camera keeps the character where it stood at time 0.
    float now[3] = {0, 0, 0};
    if (settings.follow) character_origin(s.character, pose, now);
    for (int k = 0; k < 3; ++k) orbit.follow[k] = settings.follow ? now[k] - s.origin0[k] : 0.0f;
    gl::DrawDesc desc;
    desc.view = settings.view;
    desc.camera = orbit.camera();
    s.gpu.draw(renderer, s.character, material(pose), desc, *target);
    gpu_ms = s.gpu.timings.deform_ms + s.gpu.timings.weights_ms + s.gpu.timings.shading_ms;  // every part
  }

  std::string screenshot(const std::string& path) {
    std::vector<uint8_t> rgba;
    target->read_rgba8(rgba);
    return io::write_image(path, {rgba.data(), target_w, target_h, 4, 8, 0}).message;
  }

  // The beyond-the-talk settings (the compute path runs them; what it cannot is said in the status line).
  void strain_panel() {
    StrainOptions& o = settings.strain;
    if (enum_combo("measure", o.measure))
      if (Status e = scene().gpu.ensure_strain(scene().character, o.measure); !e) error = e.message;
    int iterations = int(o.iterations);
    if (ImGui::SliderInt("iterations", &iterations, 0, 16)) o.iterations = uint32_t(iterations);
    ImGui::SliderFloat("power", &o.power, 0.25f, 4.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    ImGui::SliderFloat("attack (s)", &o.attack, 0.0f, 1.0f, "%.3f");
    ImGui::SliderFloat("release (s)", &o.release, 0.0f, 2.0f, "%.3f");
    if (!scene().gpu.parts.empty())
      if (Status e = gl::Renderer::supports(scene().gpu.parts[0]->mesh, {.path = settings.path, .strain = o});
          !e)
        ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%s: shown as the plain area frame",
                           e.message.c_str());
  }

  void panel() {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(400, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("wrinkles");
    ImGui::PushItemWidth(230);
    if (scenes.size() > 1) {
      const char* names[2] = {scenes[0]->name.c_str(), scenes[1]->name.c_str()};
      int c = int(current);
      if (ImGui::Combo("scene", &c, names, 2) && size_t(c) != current) switch_scene(size_t(c));
    } else {
      ImGui::TextUnformatted(scene().name.c_str());
    }
    if (scene().character.generic_maps)
      ImGui::TextColored(ImVec4(0.7f, 0.8f, 1.0f, 1.0f), "generic wrinkle maps: give a rig for your own");
    // What just happened stays in view at the top (at the bottom it fell off a 720-pixel window).
    if (!error.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.35f, 1.0f), "%s", error.c_str());
    if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
    ImGui::Text("CPU %.2f ms   GPU %.2f ms", cpu_ms, gpu_ms);
    if (ImGui::Button(playing ? "pause" : "play")) playing = !playing;
    ImGui::SameLine();
    ImGui::SliderFloat("time", &time, 0.0f, scene().duration, "%.2f s");
    io::Character& c = scene().character;
    if (c.has_rig && !c.rig.regions.empty()) {
      ImGui::Separator();
      ImGui::TextUnformatted(c.rig.signed_form ? "regions (-1 stretch .. +1 compress)"
                                               : "regions x maps (0 .. 1)");
      const size_t per = sliders_per_region(c.rig);
      const float lo = c.rig.signed_form ? -1.0f : 0.0f;
      for (size_t at = 0; at < slider.size(); ++at) {
        const size_t r = at / per, j = at % per;
        ImGui::PushID(int(at));
        if (ImGui::SmallButton("key")) {
          // Half a frame at 24 fps: a key that close to an existing one replaces it. A morph-driven
          // weight becomes a curve (rig.h, set_key): the status line says so, so it is not silent.
          io::WeightSource& source = slider_source(c.rig, r, j);
          const bool was_morph =
              source.kind == io::WeightSource::Kind::morph || source.kind == io::WeightSource::Kind::capture;
          io::set_key(source, time, slider[at], lo, kKeySnap);
          char line[200];
          std::snprintf(line, sizeof line, "keyed %s = %+.3g at %.3g s%s", slider_name(c.rig, r, j).c_str(),
                        double(slider[at]), double(time),
                        was_morph ? " (its morph or capture drive is replaced by this curve)" : "");
          status = line;
          held[at] = 0;  // the curve holds the value now
        }
        ImGui::SameLine();
        if (!c.rig.signed_form) ImGui::PushItemWidth(150);  // room for REGION.MAP
        if (ImGui::SliderFloat(slider_name(c.rig, r, j).c_str(), &slider[at], lo, 1.0f,
                               c.rig.signed_form ? "%+.2f" : "%.2f") ||
            ImGui::IsItemActive()) {
          held[at] = 1;
          held_time[at] = time;
        }
        // A long name is cut at the panel's edge: hovering the slider shows it whole.
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", slider_name(c.rig, r, j).c_str());
        if (!c.rig.signed_form) ImGui::PopItemWidth();
        ImGui::PopID();
      }
      if (ImGui::Button("Save rig")) {
        std::string e = saved_rig_path(temp, scene()).message;
        if (e.empty()) e = io::save_rig(c.rig, scene().path).message;
        if (e.empty())
          status = "saved " + scene().path + " (previous: " + scene().path + ".bak)";
        else
          error = e;
      }
    }
    ImGui::Separator();
    ImGui::Checkbox("animated", &settings.animated);
    ImGui::SameLine();
    ImGui::Checkbox("dynamic", &settings.dynamic);
    ImGui::SameLine();
    if (ImGui::Checkbox("follow", &settings.follow)) frame_camera();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("the camera moves with the character (a walk, a run)");
    if (c.has_rig && (!c.base_color.pixels.empty() || !c.base_occlusion.pixels.empty())) {
      ImGui::SameLine();
      ImGui::Checkbox("colour layers", &settings.layers);
    }
    if (enum_combo("smoothing", settings.smoothing)) rebuild_mesh();
    enum_combo("GPU path", settings.path);
    strain_panel();
    enum_combo("blend", settings.blend);
    ImGui::SliderFloat("gain stretch", &settings.gain_stretch, 0.0f, 10.0f);
    ImGui::SliderFloat("gain compress", &settings.gain_compress, 0.0f, 10.0f);
    if (c.has_rig && c.rig.regions.size() > 1) {
      // beyond the talk: only the K strongest regions shade (0 = all); saved with the rig.
      int top_k = int(c.rig.top_k);
      if (ImGui::SliderInt("top-K regions", &top_k, 0, int(c.rig.regions.size()), top_k == 0 ? "all" : "%d"))
        c.rig.top_k = uint32_t(top_k);
    }
    if (enum_combo("bias", settings.bias)) rebuild_mesh();
    enum_combo("view", settings.view);
    ImGui::PopItemWidth();
    panel_right = ImGui::IsWindowCollapsed() ? 0.0f : ImGui::GetWindowPos().x + ImGui::GetWindowSize().x;
    ImGui::End();
  }
};

App* g_app = nullptr;

void on_drop(GLFWwindow*, int count, const char** paths) {
  for (int i = 0; i < count; ++i) g_app->dropped.push_back(paths[i]);
}

// Input arrives through callbacks (installed before ImGui's, which chain to them): a key press is
// queued, so a tap shorter than a frame is not missed, and any event counts, so an idle, paused
// viewer can sleep until the next one instead of redrawing (it drew at full speed, 180 % CPU).
std::vector<int> g_pressed_keys;
unsigned g_events = 0;
void on_key(GLFWwindow*, int key, int, int action, int) {
  ++g_events;
  if (action == GLFW_PRESS) g_pressed_keys.push_back(key);
}
void on_cursor(GLFWwindow*, double, double) { ++g_events; }
void on_button(GLFWwindow*, int, int, int) { ++g_events; }
void on_scroll(GLFWwindow*, double, double) { ++g_events; }
void on_size(GLFWwindow*, int, int) { ++g_events; }
void on_char(GLFWwindow*, unsigned) { ++g_events; }

struct ViewOptions {
  std::string file, screenshot_path, window_shot_path;
  std::vector<std::string> drops, nodes;
  std::map<std::string, float> sets;
  float time = -1, frame_time = -1;
  bool exit_after = false, animated = true, dynamic = true, key = false, save = false, layers = true;
  bool generic_maps = true, follow = false;
  uint32_t width = 1280, height = 720;
  gl::View view = gl::View::shaded;
  gl::WeightPath path = gl::WeightPath::compute;
  bool view_given = false, path_given = false;
  std::vector<std::pair<std::string, std::string>>
      strain_args;  // the beyond-the-talk options, over the rig's
  bool scripted() const { return exit_after || !screenshot_path.empty() || !window_shot_path.empty(); }
};

// One option into `o`; false (and the message printed) when its value is bad.
bool view_option(const std::string& a, const char* v, ViewOptions& o) {
  StrainOptions check;
  float step = 0;
  bool ok = true;
  if (a != "--step" && tools::strain_option("view", a, v, check, step, ok)) {
    o.strain_args.emplace_back(a, v);
    return ok;
  }
  if (a == "--exit")
    o.exit_after = true;
  else if (a == "--key")
    o.key = true;
  else if (a == "--save")
    o.save = true;
  else if (a == "--no-animated")
    o.animated = false;
  else if (a == "--no-dynamic")
    o.dynamic = false;
  else if (a == "--no-layers")
    o.layers = false;
  else if (a == "--no-generic-maps")
    o.generic_maps = false;
  else if (a == "--follow")
    o.follow = true;
  else if (a == "--time" || a == "--frame-time")
    return tools::number_option("view", a, v, a == "--time" ? o.time : o.frame_time, 0, tools::kMaxTime);
  else if (a == "--screenshot" || a == "--window-screenshot") {
    if (io::image_format(v) == io::ImageFormat::none) {
      fail(a + " " + v + ": the name must end in .png, .jpg or .jpeg (the format is chosen by it)", 2);
      return false;
    }
    (a == "--screenshot" ? o.screenshot_path : o.window_shot_path) = v;
  } else if (a == "--drop")
    o.drops.push_back(v);
  else if (a == "--node")
    o.nodes.push_back(v);
  else if (a == "--size")
    return tools::size_option("view", v, o.width, o.height);
  else if (a == "--set") {
    const std::string s = v;
    const size_t eq = s.find('=');
    float value;
    if (eq == std::string::npos || eq == 0 || !tools::parse_float(s.c_str() + eq + 1, value) || value < -1 ||
        value > 1) {
      fail(
          "--set must be REGION=VALUE with VALUE in [-1, 1], or REGION.MAP=VALUE (a maps rig) with VALUE in "
          "[0, 1]; got '" +
              s + "'",
          2);
      return false;
    }
    o.sets[s.substr(0, eq)] = value;
  } else if (a == "--view") {
    o.view_given = true;
    return tools::enum_option("view", a, v, o.view);
  } else if (a == "--path") {
    o.path_given = true;
    return tools::enum_option("view", a, v, o.path);
  } else {
    fail("unknown option '" + a + "' (try --help)", 2);
    return false;
  }
  return true;
}

// The scenes: the file, or the built-in demo scenes written to the temporary folder `temp` (made
// here, "" when not). "" or what failed.
std::string load_scenes(const ViewOptions& o, App& app, std::string& temp) {
  if (!o.file.empty()) {
    app.scenes.push_back(std::make_unique<Scene>());
    return load_scene(o.file, nullptr, *app.scenes.back(), o.nodes, o.generic_maps).message;
  }
  char pattern[] = "/tmp/wrinkles-view-XXXXXX";
  if (!mkdtemp(pattern)) return std::string("cannot create a temporary folder: ") + std::strerror(errno);
  temp = pattern;
  tools::DemoAssets assets;
  std::vector<std::string> written;
  std::string error = tools::write_demo_assets(temp, assets, written);
  for (const char* rig : {"face.rig.json", "sleeve.rig.json"})
    if (error.empty()) {
      app.scenes.push_back(std::make_unique<Scene>());
      error = load_scene(temp + "/" + rig, nullptr, *app.scenes.back()).message;
      app.scenes.back()->name =
          rig == std::string("face.rig.json") ? "face (animated wrinkles)" : "sleeve (dynamic wrinkles)";
    }
  return error;
}

// The command line's settings over the scene's; -1 to go on, else the exit code.
int apply_options(const ViewOptions& o, App& app) {
  app.adopt_settings();
  app.fixed = o.sets;
  for (const auto& [name, value] : o.sets) {
    const io::Character& c = app.scene().character;
    bool found = false;
    if (c.has_rig)
      for (size_t r = 0; r < c.rig.regions.size(); ++r)
        for (size_t j = 0; j < sliders_per_region(c.rig); ++j) found |= slider_name(c.rig, r, j) == name;
    if (!found) {
      // REGION.MAP where the region is there but the map is not: name the maps it has.
      const size_t dot = name.rfind('.');
      const std::string region = dot == std::string::npos ? name : name.substr(0, dot);
      const bool region_found =
          c.has_rig && std::any_of(c.rig.regions.begin(), c.rig.regions.end(),
                                   [&](const io::Region& r) { return r.name == region; });
      if (region_found && dot != std::string::npos && !c.rig.signed_form) {
        std::string maps;
        for (const io::WrinkleMap& m : c.rig.maps) maps += (maps.empty() ? "" : ", ") + m.name;
        return fail(app.scene().path + ": --set " + name + ": the rig has no map named '" +
                        name.substr(dot + 1) + "' (its maps: " + maps + ")",
                    2);
      }
      return fail(app.scene().path + ": no region named '" + name + "' (--set" +
                      (c.has_rig && !c.rig.signed_form ? " takes REGION.MAP" : "") + ")",
                  2);
    }
    // A map slider runs 0 .. 1, a signed region -1 .. 1.
    if (!c.rig.signed_form && value < 0)
      return fail(
          "--set " + name + "=" + std::to_string(value) + ": a map slider (REGION.MAP) takes VALUE in [0, 1]",
          2);
  }
  app.settings.animated = o.animated;
  app.settings.layers = o.layers;
  app.generic_maps = o.generic_maps;
  app.settings.follow = o.follow;
  float step = 0;
  bool ok = true;
  for (const auto& [a, v] : o.strain_args)
    tools::strain_option("view", a, v.c_str(), app.settings.strain, step, ok);
  if (Status e = validate(app.settings.strain); !e) return fail(e.message, 2);
  if (app.settings.strain.measure != Measure::area)
    if (Status e = app.scene().gpu.ensure_strain(app.scene().character, app.settings.strain.measure); !e)
      return fail(e.message);
  app.settings.dynamic = o.dynamic && app.settings.dynamic;
  if (o.view_given) app.settings.view = o.view;
  if (o.path_given) app.settings.path = o.path;
  if (o.time >= 0) {
    app.time = o.time;
    app.playing = false;
  }
  if (o.scripted() || !o.sets.empty()) app.playing = false;
  app.frame_at(o.frame_time >= 0 ? o.frame_time : app.time);  // as `render` frames that pose
  return -1;
}

void start_imgui(gl::Window& window) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui::StyleColorsDark();
  glfwSetKeyCallback(window.handle(), on_key);
  glfwSetCursorPosCallback(window.handle(), on_cursor);
  glfwSetMouseButtonCallback(window.handle(), on_button);
  glfwSetScrollCallback(window.handle(), on_scroll);
  glfwSetFramebufferSizeCallback(window.handle(), on_size);
  glfwSetCharCallback(window.handle(), on_char);
  ImGui_ImplGlfw_InitForOpenGL(window.handle(), true);
  ImGui_ImplOpenGL3_Init("#version 450");
  glfwSetDropCallback(window.handle(), on_drop);
}

// The camera (drag to orbit, right or middle drag to pan, wheel to zoom) and the keys (space plays,
// P saves a screenshot, R resets the camera, F frames the character, Esc or Q quits), when the panel
// does not want them.
void handle_input(gl::Window& window, App& app, double& last_x, double& last_y) {
  ImGuiIO& io = ImGui::GetIO();
  double x, y;
  glfwGetCursorPos(window.handle(), &x, &y);
  if (!io.WantCaptureMouse) {
    if (glfwGetMouseButton(window.handle(), GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
      app.orbit.yaw -= float(x - last_x) * 0.3f;
      app.orbit.pitch = std::clamp(app.orbit.pitch + float(y - last_y) * 0.3f, -89.0f, 89.0f);
    }
    if (glfwGetMouseButton(window.handle(), GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
        glfwGetMouseButton(window.handle(), GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
      float right[3], up[3];
      app.orbit.axes(right, up);
      const float k = app.orbit.distance * 0.0015f;
      for (int i = 0; i < 3; ++i)
        app.orbit.target[i] += (-float(x - last_x) * right[i] + float(y - last_y) * up[i]) * k;
    }
    if (io.MouseWheel != 0) app.orbit.distance *= std::pow(0.9f, io.MouseWheel);
  }
  last_x = x;
  last_y = y;
  for (int key_pressed : std::exchange(g_pressed_keys, {})) {
    if (io.WantCaptureKeyboard) continue;
    if (key_pressed == GLFW_KEY_SPACE) app.playing = !app.playing;
    if (key_pressed == GLFW_KEY_R) app.reset_camera();
    if (key_pressed == GLFW_KEY_F) app.frame_camera();
    if (key_pressed == GLFW_KEY_ESCAPE || key_pressed == GLFW_KEY_Q)
      glfwSetWindowShouldClose(window.handle(), GLFW_TRUE);
    if (key_pressed == GLFW_KEY_P && app.target) {
      const std::string shot = "wrinkles-screenshot-" + std::to_string(++app.screenshots) + ".png";
      const std::string e = app.screenshot(shot);
      app.status = e.empty() ? "saved " + shot : "";
      if (!e.empty()) app.error = e;
    }
  }
}

// What the first frame does for a script: --screenshot, --key (the --set values keyed at the time),
// --save. -1 to go on, else the exit code.
int first_frame_actions(const ViewOptions& o, App& app) {
  if (!o.screenshot_path.empty()) {
    if (std::string e = app.screenshot(o.screenshot_path); !e.empty()) return fail(e);
    std::printf("wrinkles view: wrote %s (%ux%u, the 3D view)\n", o.screenshot_path.c_str(), app.target_w,
                app.target_h);
  }
  if (!o.key && !o.save) return -1;
  io::Character& c = app.scene().character;
  if (!c.has_rig) return fail(app.scene().path + ": --key and --save need a rig file", 2);
  if (o.key)
    for (size_t r = 0; r < c.rig.regions.size(); ++r)
      for (size_t j = 0; j < sliders_per_region(c.rig); ++j)
        if (auto it = app.fixed.find(slider_name(c.rig, r, j)); it != app.fixed.end()) {
          io::WeightSource& source = slider_source(c.rig, r, j);
          if (source.kind == io::WeightSource::Kind::morph || source.kind == io::WeightSource::Kind::capture)
            std::fprintf(stderr,
                         "wrinkles view: %s: its morph or capture drive is replaced by a keyed curve\n",
                         slider_name(c.rig, r, j).c_str());
          io::set_key(source, app.time, it->second, c.rig.signed_form ? -1.0f : 0.0f, kKeySnap);
        }
  if (o.save) {
    if (Status e = saved_rig_path(app.temp, app.scene()); !e) return fail(e.message);
    if (Status e = io::save_rig(c.rig, app.scene().path); !e) return fail(e.message);
    std::printf("wrinkles view: saved %s\n", app.scene().path.c_str());
  }
  return -1;
}

// The window as shown, panel included (the back buffer, before the swap), to a PNG.
int window_screenshot(const std::string& path, int fw, int fh) {
  std::vector<uint8_t> rgba;
  gl::read_window_rgba8(uint32_t(fw), uint32_t(fh), rgba);
  if (Status e = io::write_image(path, {rgba.data(), uint32_t(fw), uint32_t(fh), 4, 8, 0}); !e)
    return fail(e.message);
  std::printf("wrinkles view: wrote %s (%dx%d, the window)\n", path.c_str(), fw, fh);
  return -1;
}

// The frames, until the window closes or a script is done: 0, or the exit code of a failure.
int run_frames(const ViewOptions& o, gl::Window& window, App& app) {
  double last_x = 0, last_y = 0;
  unsigned seen_events = 0;
  int quiet_frames = 0;
  auto last = std::chrono::steady_clock::now();
  for (int frame = 0; !window.should_close() && !tools::stop_requested(); ++frame) {
    // Paused and nothing happened for a few frames (ImGui settles hover states over 2-3): sleep until
    // an event, or a second (the panel's frame times stay fresh). Playing, or scripted, runs free.
    if (!app.playing && !o.scripted() && quiet_frames > 3 && app.dropped.empty())
      glfwWaitEventsTimeout(1.0);
    else
      window.poll_events();
    quiet_frames = g_events == seen_events ? quiet_frames + 1 : 0;
    seen_events = g_events;
    for (const std::string& d : std::exchange(app.dropped, {})) app.load_dropped(d);
    const auto now = std::chrono::steady_clock::now();
    const float dt = std::chrono::duration<float>(now - last).count();
    last = now;
    if (app.playing) app.time = std::fmod(app.time + dt, app.scene().duration);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handle_input(window, app, last_x, last_y);
    app.panel();
    ImGui::Render();

    int fw = 0, fh = 0;
    window.framebuffer_size(fw, fh);
    fw = std::max(fw, 16);
    fh = std::max(fh, 16);
    const int left = app.view_left(fw);
    const auto cpu_start = std::chrono::steady_clock::now();
    app.render(uint32_t(fw - left), uint32_t(fh));
    app.cpu_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpu_start).count();
    if (frame == 0)
      if (const int r = first_frame_actions(o, app); r >= 0) return r;
    glViewport(0, 0, fw, fh);
    if (left > 0) {  // the strip under the panel: the view's background
      const gl::DrawDesc background;
      glClearColor(background.clear_color[0], background.clear_color[1], background.clear_color[2], 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    app.target->blit_to_default(left, 0);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    // ImGui lays out auto-sized windows over the first frames: the window shot is taken on the third.
    if (frame == 2 && !o.window_shot_path.empty())
      if (const int r = window_screenshot(o.window_shot_path, fw, fh); r >= 0) return r;
    window.swap_buffers();
    if (o.exit_after && (o.window_shot_path.empty() || frame >= 2)) break;
  }
  return 0;
}

}  // namespace

int view(int argc, char** argv) {
  ViewOptions o;
  tools::CommandLine cl(tools::view_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  o.file = cl.file();
  for (const auto& [a, text] : cl.options())
    if (!view_option(a, text.c_str(), o)) return 2;

  Status opened;
  tools::poll_stop_requests();  // Ctrl-C closes the viewer as its window would, temporary folder and all
  std::unique_ptr<gl::Window> window =
      gl::Window::open("wrinkles view", int(o.width), int(o.height), opened, true, {.debug = false});
  if (!window)
    return fail(opened.message +
                " (the viewer needs a display; for a headless machine: xvfb-run wrinkles view ...)");
  App app;
  g_app = &app;
  if (Status e = app.renderer.init(); !e) return fail(e.message);
  app.renderer.set_timing(true);
  std::string temp;
  const std::string error = load_scenes(o, app, temp);
  struct RemoveTemp {
    std::string dir;
    ~RemoveTemp() {
      if (!dir.empty()) std::filesystem::remove_all(dir);
    }
  } remove_temp{temp};
  app.temp = temp;
  if (!error.empty()) return fail(error);
  if (const int r = apply_options(o, app); r >= 0) return r;
  start_imgui(*window);
  for (const std::string& d : o.drops) app.dropped.push_back(d);
  const int code = run_frames(o, *window, app);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  return code;
}

}  // namespace wr::viewer
