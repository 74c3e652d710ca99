// The wrinkle rig file: JSON (nlohmann), every field checked with the JSON path of its problem.
// docs/rig-format.md documents each field; keep the two in step.
#include "wrinkles/io/rig.h"

#include "wrinkles/io/image.h"

#include "wrinkles/io/atomic_file.h"

#include "text.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

namespace wr::io {
namespace {

using nlohmann::json;

struct Problem {
  std::string message;
  Result code = Result::invalid_data;
};

class Reader {
 public:
  explicit Reader(std::string base_dir) : base_dir_(std::move(base_dir)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message,
                         Result code = Result::invalid_data) const {
    throw Problem{(path.empty() ? "the file" : path) + ": " + message, code};  // "" is the top level
  }

  // Checks that `obj` at `path` is an object holding only `allowed` keys.
  void object(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) const {
    if (!obj.is_object()) fail(path, std::string("must be an object, not ") + obj.type_name());
    for (const auto& item : obj.items()) {
      const std::string key = item.key();  // a plain variable: clang 14 cannot capture bindings
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }))
        fail(join(path, key), "unknown field (allowed: " + list(allowed) + ")");
    }
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string list(std::initializer_list<const char*> names) {
    std::string s;
    for (const char* n : names) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, std::string("must be a string, not ") + v.type_name());
    return v.get<std::string>();
  }
  float number(const json& v, const std::string& path, double lo = -1e30, double hi = 1e30) const {
    if (!v.is_number()) fail(path, std::string("must be a number, not ") + v.type_name());
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi)
      fail(path, v.dump() + " is outside [" + fmt(lo) + ", " + fmt(hi) + "]");
    return float(d);
  }
  static std::string fmt(double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", d);
    return buf;
  }
  template <class E>
  E choice(const json& v, const std::string& path,
           std::initializer_list<std::pair<const char*, E>> options) const {
    const std::string s = string(v, path);
    std::string names;
    for (const auto& [name, value] : options) {
      if (s == name) return value;
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    fail(path, "\"" + s + "\" is not one of " + names);
  }
  // One of an enum's values by its name (the enum's one table, names.h).
  template <NamedEnum E>
  E named(const json& v, const std::string& path) const {
    E value{};
    const std::string s = string(v, path);
    if (!parse_name(s, value)) fail(path, "\"" + s + "\" is not one of " + name_list<E>());
    return value;
  }
  // A file named relative to the rig; it must exist.
  std::string file(const json& v, const std::string& path, std::string& resolved) const {
    const std::string name = string(v, path);
    if (name.empty()) fail(path, "is empty");
    const std::filesystem::path p = std::filesystem::path(name).is_absolute()
                                        ? std::filesystem::path(name)
                                        : std::filesystem::path(base_dir_) / name;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      fail(path, "file \"" + name + "\" not found", Result::file_not_found);
    resolved = p.string();
    return name;
  }

  // {"morph": {NAME: c, ...}} or {"capture": {ARKIT_NAME: c, ...}} at `path`.
  WeightSource coefficients(const json& v, const std::string& path, WeightSource::Kind kind) const {
    const bool capture = kind == WeightSource::Kind::capture;
    const char* key = capture ? "capture" : "morph";
    object(v, path, {key});
    const json& m = v[key];
    if (!m.is_object() || m.empty())
      fail(join(path, key), capture
                                ? "must be an object of ARKit blendshape names and coefficients"
                                : "must be an object of morph target names (or indices) and coefficients");
    WeightSource s;
    s.kind = kind;
    for (const auto& [name, c] : m.items()) {
      if (capture && arkit_index(name) < 0)
        fail(join(join(path, key), name), "is not an ARKit blendshape (eyeBlinkLeft ... tongueOut)");
      s.morph_names.push_back(name);
      s.morph_coefficients.push_back(number(c, join(join(path, key), name), -1e6, 1e6));
    }
    return s;
  }

  WeightSource source(const json& v, const std::string& path, bool signed_weight) const {
    WeightSource s;
    const double lo = signed_weight ? -1.0 : 0.0;
    if (v.is_number()) {
      s.kind = WeightSource::Kind::constant;
      s.value = number(v, path, lo, 1.0);
      return s;
    }
    if (!v.is_object())
      fail(path,
           std::string("must be a number, {\"keys\": ...}, {\"morph\": ...} or {\"capture\": ...}, not ") +
               v.type_name());
    if (v.contains("capture")) return coefficients(v, path, WeightSource::Kind::capture);
    if (v.contains("morph")) return coefficients(v, path, WeightSource::Kind::morph);
    object(v, path, {"keys", "interpolation"});
    s.kind = WeightSource::Kind::curve;
    if (v.contains("interpolation"))
      s.curve.interpolation = named<Interpolation>(v["interpolation"], join(path, "interpolation"));
    if (!v.contains("keys")) fail(join(path, "keys"), "is required");
    const json& keys = v["keys"];
    if (!keys.is_array() || keys.empty()) fail(join(path, "keys"), "must be a non-empty array");
    for (size_t i = 0; i < keys.size(); ++i) {
      const std::string kp = join(path, "keys") + "[" + std::to_string(i) + "]";
      Key k;
      if (keys[i].is_array()) {
        if (keys[i].size() != 2) fail(kp, "must be [time, value]");
        k.time = number(keys[i][0], kp + "[0]");
        k.value = number(keys[i][1], kp + "[1]", lo, 1.0);
      } else {
        object(keys[i], kp, {"time", "value", "in_tangent", "out_tangent"});
        if (!keys[i].contains("time") || !keys[i].contains("value")) fail(kp, "needs time and value");
        k.time = number(keys[i]["time"], kp + ".time");
        k.value = number(keys[i]["value"], kp + ".value", lo, 1.0);
        if (keys[i].contains("in_tangent") || keys[i].contains("out_tangent")) {
          k.has_tangents = true;
          if (keys[i].contains("in_tangent"))
            k.in_tangent = number(keys[i]["in_tangent"], kp + ".in_tangent");
          if (keys[i].contains("out_tangent"))
            k.out_tangent = number(keys[i]["out_tangent"], kp + ".out_tangent");
        }
      }
      s.curve.keys.push_back(k);
    }
    // The times' order (and finiteness) is the core's check on every channel: curves.h validate().
    if (Status st = validate(s.curve); !st) throw Problem{join(path, st.message)};
    return s;
  }

 private:
  std::string base_dir_;
};

// mesh: the glTF file and the nodes the maps apply to.
void read_mesh(const json& j, const Reader& r, Rig& rig) {
  if (!j.contains("mesh")) r.fail("mesh", "is required");
  r.object(j["mesh"], "mesh", {"file", "node", "nodes"});
  if (!j["mesh"].contains("file")) r.fail("mesh.file", "is required");
  rig.mesh_file = r.file(j["mesh"]["file"], "mesh.file", rig.mesh_path);
  if (j["mesh"].contains("node") && j["mesh"].contains("nodes"))
    r.fail("mesh.nodes", "give node or nodes, not both");
  auto node_name = [&](const json& n, const std::string& where) {
    if (n.is_number_integer() && n.get<int64_t>() >= 0) return std::to_string(n.get<int64_t>());
    if (n.is_string() && !n.get<std::string>().empty()) return n.get<std::string>();
    r.fail(where, "must be a node name or a node index");
  };
  if (j["mesh"].contains("node")) rig.nodes.push_back(node_name(j["mesh"]["node"], "mesh.node"));
  if (j["mesh"].contains("nodes")) {
    const json& list = j["mesh"]["nodes"];
    if (!list.is_array() || list.empty())
      r.fail("mesh.nodes", "must be a non-empty list of node names or indices");
    for (size_t k = 0; k < list.size(); ++k)
      rig.nodes.push_back(node_name(list[k], "mesh.nodes[" + std::to_string(k) + "]"));
  }
}

// wrinkle_maps (the talk's two, signed form) or maps (K maps, general form).
void read_maps(const json& j, const Reader& r, Rig& rig) {
  const bool two = j.contains("wrinkle_maps"), many = j.contains("maps");
  if (two == many)
    r.fail(two ? "maps" : "wrinkle_maps",
           two ? "give either wrinkle_maps (stretch and compress) or maps, not both"
               : "is required (or maps, for K maps)");
  rig.signed_form = two;
  if (two) {
    r.object(j["wrinkle_maps"], "wrinkle_maps",
             {"stretch", "compress", "compress_u", "compress_v", "stretch_u", "stretch_v"});
    // kStretchMap, kCompressMap, then the beyond-the-talk directional roles where given (the signed weight does
    // not drive them; the directional measure does)
    for (const char* role : {"stretch", "compress", "compress_u", "compress_v", "stretch_u", "stretch_v"}) {
      const std::string p = std::string("wrinkle_maps.") + role;
      if (!j["wrinkle_maps"].contains(role)) {
        if (rig.maps.size() < 2) r.fail(p, "is required");
        continue;
      }
      WrinkleMap m;
      m.name = role;
      m.file = r.file(j["wrinkle_maps"][role], p, m.path);
      rig.maps.push_back(m);
    }
    // The two maps' colour and occlusion variants, by role.
    for (const auto& [key, color] : {std::pair{"color_maps", true}, {"occlusion_maps", false}}) {
      if (!j.contains(key)) continue;
      r.object(j[key], key, {"stretch", "compress", "compress_u", "compress_v", "stretch_u", "stretch_v"});
      for (WrinkleMap& m : rig.maps)
        if (j[key].contains(m.name))
          (color ? m.color : m.occlusion) = r.file(j[key][m.name], std::string(key) + "." + m.name,
                                                   color ? m.color_path : m.occlusion_path);
    }
  } else {
    if (j.contains("color_maps") || j.contains("occlusion_maps"))
      r.fail(j.contains("color_maps") ? "color_maps" : "occlusion_maps",
             "is for wrinkle_maps rigs; a maps rig names each map's color and occlusion");
    const json& maps = j["maps"];
    if (!maps.is_array() || maps.empty()) r.fail("maps", "must be a non-empty array of {\"name\", \"file\"}");
    std::set<std::string> names;
    for (size_t i = 0; i < maps.size(); ++i) {
      const std::string p = "maps[" + std::to_string(i) + "]";
      r.object(maps[i], p, {"name", "file", "color", "occlusion"});
      if (!maps[i].contains("name") || !maps[i].contains("file")) r.fail(p, "needs name and file");
      WrinkleMap m;
      m.name = r.string(maps[i]["name"], p + ".name");
      if (m.name.empty() || !names.insert(m.name).second)
        r.fail(p + ".name", "\"" + m.name + "\" is empty or used twice");
      m.file = r.file(maps[i]["file"], p + ".file", m.path);
      if (maps[i].contains("color")) m.color = r.file(maps[i]["color"], p + ".color", m.color_path);
      if (maps[i].contains("occlusion"))
        m.occlusion = r.file(maps[i]["occlusion"], p + ".occlusion", m.occlusion_path);
      rig.maps.push_back(m);
    }
  }
}

void read_masks(const json& j, const Reader& r, Rig& rig) {
  if (j.contains("masks")) {
    const json& masks = j["masks"];
    if (!masks.is_array())
      r.fail("masks", "must be an array of mask texture files (four regions each, r g b a)");
    for (size_t i = 0; i < masks.size(); ++i) {
      std::string resolved;
      rig.masks.push_back(r.file(masks[i], "masks[" + std::to_string(i) + "]", resolved));
      rig.mask_paths.push_back(resolved);
    }
  }
}

// One region: its mask channel and its weight source(s).
Region read_region(const json& reg, const std::string& p, size_t i, const Reader& r, const Rig& rig,
                   std::set<std::string>& names) {
  r.object(reg, p, {"name", "mask", "channel", "weight", "weights"});
  Region region;
  if (!reg.contains("name")) r.fail(p + ".name", "is required");
  region.name = r.string(reg["name"], p + ".name");
  if (region.name.empty() || !names.insert(region.name).second)
    r.fail(p + ".name", "\"" + region.name + "\" is empty or used twice");
  region.mask = uint32_t(i / 4);
  region.channel = uint32_t(i % 4);
  if (reg.contains("mask")) {
    if (!reg["mask"].is_number_integer() || reg["mask"].get<int64_t>() < 0 ||
        reg["mask"].get<int64_t>() > 4095)
      r.fail(p + ".mask", "must be an index into masks (a whole number in [0, 4095])");
    region.mask = uint32_t(reg["mask"].get<int64_t>());
  }
  if (!rig.masks.empty() && region.mask >= rig.masks.size())
    r.fail(p + ".mask",
           std::to_string(region.mask) + " is out of range (" + std::to_string(rig.masks.size()) + " masks)");
  if (reg.contains("channel"))
    region.channel =
        r.choice<uint32_t>(reg["channel"], p + ".channel", {{"r", 0u}, {"g", 1u}, {"b", 2u}, {"a", 3u}});
  if (rig.signed_form) {
    if (reg.contains("weights"))
      r.fail(p + ".weights", "is for rigs with maps; a wrinkle_maps rig takes one signed weight");
    if (!reg.contains("weight")) r.fail(p + ".weight", "is required");
    region.weight = r.source(reg["weight"], p + ".weight", true);
  } else {
    if (reg.contains("weight"))
      r.fail(p + ".weight", "is for wrinkle_maps rigs; a maps rig takes weights per map");
    if (!reg.contains("weights") || !reg["weights"].is_object())
      r.fail(p + ".weights", "must be an object of map names and weights");
    region.map_weights.resize(rig.maps.size());
    for (const auto& item : reg["weights"].items()) {
      const std::string map = item.key();
      const json& value = item.value();
      const auto it =
          std::find_if(rig.maps.begin(), rig.maps.end(), [&](const WrinkleMap& m) { return m.name == map; });
      if (it == rig.maps.end()) r.fail(p + ".weights." + map, "names no map");
      region.map_weights[size_t(it - rig.maps.begin())] = r.source(value, p + ".weights." + map, false);
    }
  }
  return region;
}

void read_regions(const json& j, const Reader& r, Rig& rig) {
  if (!j.contains("regions")) r.fail("regions", "is required");
  const json& regions = j["regions"];
  if (!regions.is_array() || regions.empty()) r.fail("regions", "must be a non-empty array");
  if (rig.masks.empty() && regions.size() > 1)
    r.fail("regions", std::to_string(regions.size()) + " regions need masks");
  std::set<std::string> names;
  for (size_t i = 0; i < regions.size(); ++i) {
    const std::string p = "regions[" + std::to_string(i) + "]";
    rig.regions.push_back(read_region(regions[i], p, i, r, rig, names));
  }
}

void read_dynamic(const json& d, const Reader& r, Rig& rig) {
  r.object(d, "dynamic",
           {"enabled", "smoothing", "gain_stretch", "gain_compress", "weld_epsilon", "bias", "measure",
            "iterations", "power", "temporal"});
  if (d.contains("enabled")) {
    if (!d["enabled"].is_boolean()) r.fail("dynamic.enabled", "must be true or false");
    rig.dynamic.enabled = d["enabled"].get<bool>();
  }
  if (d.contains("smoothing"))
    rig.dynamic.smoothing = r.named<Smoothing>(d["smoothing"], "dynamic.smoothing");
  if (d.contains("gain_stretch"))
    rig.dynamic.gain_stretch = r.number(d["gain_stretch"], "dynamic.gain_stretch", 0, 100);
  if (d.contains("gain_compress"))
    rig.dynamic.gain_compress = r.number(d["gain_compress"], "dynamic.gain_compress", 0, 100);
  if (d.contains("weld_epsilon"))
    rig.dynamic.weld_epsilon = r.number(d["weld_epsilon"], "dynamic.weld_epsilon", 0, 1e30);
  if (d.contains("bias")) rig.dynamic.bias = r.named<BiasSource>(d["bias"], "dynamic.bias");
  // Beyond the talk (strain.h).
  StrainOptions& s = rig.dynamic.strain;
  if (d.contains("measure")) s.measure = r.named<Measure>(d["measure"], "dynamic.measure");
  if (d.contains("iterations")) {
    if (!d["iterations"].is_number_integer() || d["iterations"].get<int64_t>() < 0 ||
        d["iterations"].get<int64_t>() > kMaxIterations)
      r.fail("dynamic.iterations", "must be a whole number in [0, " + std::to_string(kMaxIterations) + "]");
    s.iterations = uint32_t(d["iterations"].get<int64_t>());
  }
  if (d.contains("power")) {
    s.power = r.number(d["power"], "dynamic.power", 0, 100);
    if (!(s.power > 0)) r.fail("dynamic.power", "must be > 0");
  }
  if (d.contains("temporal")) {
    const json& t = d["temporal"];
    r.object(t, "dynamic.temporal", {"attack", "release"});
    if (t.contains("attack")) s.attack = r.number(t["attack"], "dynamic.temporal.attack", 0, 1e4);
    if (t.contains("release")) s.release = r.number(t["release"], "dynamic.temporal.release", 0, 1e4);
  }
}

void read_rig(const json& j, const Reader& r, Rig& rig) {
  r.object(
      j, "",
      {"version", "mesh", "base_normal_map", "base_color", "base_occlusion", "wrinkle_maps", "color_maps",
       "occlusion_maps", "maps", "masks", "regions", "blend", "green", "dynamic", "top_k", "capture"});
  if (!j.contains("version")) r.fail("version", "is required (1)");
  if (!j["version"].is_number_integer() || j["version"].get<int64_t>() != 1)
    r.fail("version", j["version"].dump() + " is not a supported version (1)", Result::unsupported);
  read_mesh(j, r, rig);
  if (j.contains("base_normal_map"))
    rig.base_normal_map = r.file(j["base_normal_map"], "base_normal_map", rig.base_normal_map_path);
  if (j.contains("base_color")) rig.base_color = r.file(j["base_color"], "base_color", rig.base_color_path);
  if (j.contains("base_occlusion"))
    rig.base_occlusion = r.file(j["base_occlusion"], "base_occlusion", rig.base_occlusion_path);
  read_maps(j, r, rig);
  read_masks(j, r, rig);
  if (j.contains("capture")) {
    r.object(j["capture"], "capture", {"file", "fps"});
    if (!j["capture"].contains("file")) r.fail("capture.file", "is required");
    rig.capture.file = r.file(j["capture"]["file"], "capture.file", rig.capture.path);
    if (j["capture"].contains("fps"))
      rig.capture.fps = r.number(j["capture"]["fps"], "capture.fps", kMinCaptureFps, kMaxCaptureFps);
  }
  read_regions(j, r, rig);
  for (size_t i = 0; i < rig.regions.size() && rig.capture.file.empty(); ++i) {
    const Region& region = rig.regions[i];
    bool captured = region.weight.kind == WeightSource::Kind::capture;
    for (const WeightSource& w : region.map_weights) captured |= w.kind == WeightSource::Kind::capture;
    if (captured)
      r.fail("regions[" + std::to_string(i) + "]",
             "takes its weight from a capture take, but the rig has no \"capture\"");
  }
  if (j.contains("top_k")) {
    if (!j["top_k"].is_number_integer() || j["top_k"].get<int64_t>() < 0 ||
        j["top_k"].get<int64_t>() > 1000000)
      r.fail("top_k", "must be a whole number >= 0 (0 = every region)");
    rig.top_k = uint32_t(j["top_k"].get<int64_t>());
  }
  if (j.contains("blend")) rig.blend = r.named<Blend>(j["blend"], "blend");
  if (j.contains("green")) rig.green = r.named<Green>(j["green"], "green");
  if (j.contains("dynamic")) read_dynamic(j["dynamic"], r, rig);
}

}  // namespace

Status load_rig(const std::string& path, Rig& rig) {
  rig = Rig{};
  std::vector<uint8_t> bytes;
  if (Status error = read_file_bytes(path, bytes); !error) return error;  // a folder, a missing file
  const std::string text(bytes.begin(), bytes.end());
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  return load_rig_text(text, path, folder.empty() ? "." : folder.string(), rig);
}

Status load_rig_text(const std::string& text, const std::string& name, const std::string& base_dir,
                     Rig& rig) {
  rig = Rig{};
  if (text.empty()) return Status::failure(Result::data_too_short, name + ": empty file");
  json j;
  try {
    // A key given twice in one object would silently keep the last value: refused, naming it. The
    // parser calls back per key; `keys` holds one set per open object.
    std::vector<std::set<std::string>> keys;
    std::string duplicate;
    const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
      if (event == json::parse_event_t::object_start)
        keys.emplace_back();
      else if (event == json::parse_event_t::object_end && !keys.empty())
        keys.pop_back();
      else if (event == json::parse_event_t::key && !keys.empty() &&
               !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
        duplicate = parsed.get<std::string>();
      return true;
    };
    j = json::parse(text, check);
    if (!duplicate.empty())
      return Status::failure(Result::invalid_data,
                             name + ": the key \"" + detail::shortened(detail::printable(duplicate), 80) +
                                 "\" appears twice in one object (which value was meant?)");
  } catch (const json::parse_error& e) {
    return Status::failure(Result::invalid_data,
                           name + ": not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    return Status::failure(
        Result::invalid_data,
        name + ": not valid JSON (" + detail::printable(std::string(e.what()).substr(0, 120)) + ")");
  }
  try {
    rig.file = name;
    read_rig(j, Reader(base_dir), rig);
  } catch (const Problem& p) {
    rig = Rig{};
    return Status::failure(p.code, name + ": " + detail::printable(p.message));
  } catch (const json::exception& e) {
    rig = Rig{};
    return Status::failure(Result::invalid_data,
                           name + ": " + detail::printable(std::string(e.what()).substr(0, 160)));
  }
  return {};
}

std::vector<float> map_weights_at(const Rig& rig, float time, const SourceInputs& inputs, uint32_t top_k) {
  const size_t R = rig.regions.size(), K = rig.maps.size();
  std::vector<float> a(R * K, 0.0f);
  std::vector<float> rank(R, 0.0f);
  for (size_t r = 0; r < R; ++r) {
    const Region& region = rig.regions[r];
    if (rig.signed_form) {
      const float s = evaluate(region.weight, time, inputs);
      rank[r] = std::fabs(s);
      for (size_t k = 0; k < K; ++k)  // rig.maps is {stretch, compress, directional roles...}
        a[r * K + k] = rig.maps[k].name == "compress"  ? std::max(s, 0.0f)
                       : rig.maps[k].name == "stretch" ? std::max(-s, 0.0f)
                                                       : 0.0f;
    } else {
      for (size_t k = 0; k < K && k < region.map_weights.size(); ++k) {
        a[r * K + k] = std::clamp(evaluate(region.map_weights[k], time, inputs), 0.0f, 1.0f);
        rank[r] = std::max(rank[r], a[r * K + k]);
      }
    }
  }
  if (top_k > 0 && top_k < R) {
    std::vector<size_t> order(R);
    for (size_t r = 0; r < R; ++r) order[r] = r;
    // Largest first; equal weights keep the lower region index first.
    std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return rank[x] > rank[y]; });
    for (size_t i = top_k; i < R; ++i) std::fill_n(a.begin() + ptrdiff_t(order[i] * K), K, 0.0f);
  }
  return a;
}

float last_key_time(const Rig& rig) {
  float end = 0;
  auto take = [&](const WeightSource& w) {
    if (w.kind == WeightSource::Kind::curve && !w.curve.keys.empty())
      end = std::max(end, w.curve.keys.back().time);
  };
  for (const Region& r : rig.regions) {
    take(r.weight);
    for (const WeightSource& w : r.map_weights) take(w);
  }
  return end;
}

float evaluate(const WeightSource& source, float time, const SourceInputs& inputs) {
  static const std::vector<std::string> no_names;
  static const std::vector<float> no_weights;
  const std::vector<std::string>& morph_names = inputs.morph_names ? *inputs.morph_names : no_names;
  const std::vector<float>& morph_weights = inputs.morph_weights ? *inputs.morph_weights : no_weights;
  switch (source.kind) {
    case WeightSource::Kind::constant:
      return std::clamp(source.value, -1.0f, 1.0f);
    case WeightSource::Kind::curve:
      return sample(source.curve, time);
    case WeightSource::Kind::capture: {
      float sum = 0;
      if (inputs.take)
        for (size_t i = 0; i < source.morph_names.size(); ++i)
          sum += source.morph_coefficients[i] * inputs.take->sample(arkit_index(source.morph_names[i]), time);
      return std::clamp(sum, -1.0f, 1.0f);
    }
    case WeightSource::Kind::morph: {
      float sum = 0;
      for (size_t i = 0; i < source.morph_names.size(); ++i) {
        const std::string& name = source.morph_names[i];
        size_t index = morph_names.size();
        for (size_t k = 0; k < morph_names.size(); ++k)
          if (morph_names[k] == name) index = k;
        if (index == morph_names.size() && !name.empty() && name.size() <= 9 &&
            name.find_first_not_of("0123456789") == std::string::npos)
          index = std::stoul(name);  // a decimal index (at most 9 digits: no overflow)
        if (index < morph_weights.size()) sum += source.morph_coefficients[i] * morph_weights[index];
      }
      return std::clamp(sum, -1.0f, 1.0f);
    }
  }
  return 0.0f;
}

namespace {

// A float as the shortest decimal that reads back as the same float (0.3, not 0.30000001192092896).
double shortest(float f) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, f);
  *result.ptr = '\0';
  return std::strtod(text, nullptr);
}

json source_json(const WeightSource& w) {
  switch (w.kind) {
    case WeightSource::Kind::constant:
      return shortest(w.value);
    case WeightSource::Kind::morph:
    case WeightSource::Kind::capture: {
      json m = json::object();
      for (size_t i = 0; i < w.morph_names.size(); ++i)
        m[w.morph_names[i]] = shortest(w.morph_coefficients[i]);
      return json{{w.kind == WeightSource::Kind::morph ? "morph" : "capture", m}};
    }
    case WeightSource::Kind::curve: {
      json keys = json::array();
      for (const Key& k : w.curve.keys) {
        if (k.has_tangents)
          keys.push_back({{"time", shortest(k.time)},
                          {"value", shortest(k.value)},
                          {"in_tangent", shortest(k.in_tangent)},
                          {"out_tangent", shortest(k.out_tangent)}});
        else
          keys.push_back(json::array({shortest(k.time), shortest(k.value)}));
      }
      return json{{"keys", keys}, {"interpolation", to_string(w.curve.interpolation)}};
    }
  }
  return 0;
}

}  // namespace

std::string rig_text(const Rig& rig) {
  json j;
  j["version"] = 1;
  j["mesh"] = {{"file", rig.mesh_file}};
  if (rig.nodes.size() == 1)
    j["mesh"]["node"] = rig.nodes[0];
  else if (!rig.nodes.empty())
    j["mesh"]["nodes"] = rig.nodes;
  if (!rig.base_normal_map.empty()) j["base_normal_map"] = rig.base_normal_map;
  if (!rig.base_color.empty()) j["base_color"] = rig.base_color;
  if (!rig.base_occlusion.empty()) j["base_occlusion"] = rig.base_occlusion;
  if (rig.signed_form) {
    j["wrinkle_maps"] = json::object();
    for (const WrinkleMap& m : rig.maps) {
      j["wrinkle_maps"][m.name] = m.file;
      if (!m.color.empty()) j["color_maps"][m.name] = m.color;
      if (!m.occlusion.empty()) j["occlusion_maps"][m.name] = m.occlusion;
    }
  } else {
    j["maps"] = json::array();
    for (const WrinkleMap& m : rig.maps) {
      json map = {{"name", m.name}, {"file", m.file}};
      if (!m.color.empty()) map["color"] = m.color;
      if (!m.occlusion.empty()) map["occlusion"] = m.occlusion;
      j["maps"].push_back(map);
    }
  }
  if (!rig.masks.empty()) j["masks"] = rig.masks;
  j["regions"] = json::array();
  for (const Region& r : rig.regions) {
    json region = {{"name", r.name}, {"mask", r.mask}, {"channel", std::string(1, "rgba"[r.channel % 4])}};
    if (rig.signed_form) {
      region["weight"] = source_json(r.weight);
    } else {
      region["weights"] = json::object();
      for (size_t k = 0; k < r.map_weights.size() && k < rig.maps.size(); ++k)
        region["weights"][rig.maps[k].name] = source_json(r.map_weights[k]);
    }
    j["regions"].push_back(region);
  }
  if (rig.top_k) j["top_k"] = rig.top_k;
  if (!rig.capture.file.empty())
    j["capture"] = {{"file", rig.capture.file}, {"fps", shortest(rig.capture.fps)}};
  j["blend"] = to_string(rig.blend);
  j["green"] = to_string(rig.green);
  j["dynamic"] = {
      {"enabled", rig.dynamic.enabled},
      {"smoothing", to_string(rig.dynamic.smoothing)},
      {"gain_stretch", shortest(rig.dynamic.gain_stretch)},
      {"gain_compress", shortest(rig.dynamic.gain_compress)},
      {"weld_epsilon", shortest(rig.dynamic.weld_epsilon)},
      {"bias", to_string(rig.dynamic.bias)},
      {"measure", to_string(rig.dynamic.strain.measure)},
      {"iterations", rig.dynamic.strain.iterations},
      {"power", shortest(rig.dynamic.strain.power)},
      {"temporal",
       {{"attack", shortest(rig.dynamic.strain.attack)}, {"release", shortest(rig.dynamic.strain.release)}}}};
  try {
    return j.dump(2) + "\n";
  } catch (const nlohmann::json::type_error&) {
    return {};  // a string that is not UTF-8: JSON cannot hold it
  }
}

Status save_rig(const Rig& rig, const std::string& path) {
  const std::string text = rig_text(rig);
  if (text.empty())
    return Status::failure(
        Result::invalid_argument,
        path + ": a name in the rig is not UTF-8 text, which a rig file (JSON) cannot hold");
  AtomicFile out(path);
  if (!out.ok()) return out.error();
  if (std::fwrite(text.data(), 1, text.size(), out.file()) != text.size())
    return Status::failure(Result::io_error, path + ": write failed (" + std::strerror(errno) + ")");
  if (std::FILE* old = std::fopen(path.c_str(), "rb")) {
    // Keep the previous file: copy it to PATH.bak (atomically too) before the new one replaces it.
    std::string previous;
    char buffer[65536];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, old)) > 0;) previous.append(buffer, n);
    std::fclose(old);
    AtomicFile backup(path + ".bak");
    if (!backup.ok()) return backup.error();
    if (std::fwrite(previous.data(), 1, previous.size(), backup.file()) != previous.size())
      return Status::failure(Result::io_error, path + ".bak: write failed");
    if (Status e = backup.commit(); !e) return e;
  }
  return out.commit();
}

void set_key(WeightSource& source, float time, float value, float lo, float snap) {
  value = std::clamp(value, lo, 1.0f);
  if (source.kind != WeightSource::Kind::curve) {
    const float old = source.kind == WeightSource::Kind::constant ? std::clamp(source.value, lo, 1.0f) : 0.0f;
    source = WeightSource{};
    source.kind = WeightSource::Kind::curve;
    source.curve.interpolation = Interpolation::linear;
    if (time != 0.0f) source.curve.keys.push_back({.time = 0.0f, .value = old});
  }
  std::vector<Key>& keys = source.curve.keys;
  // The nearest key within `snap` takes the value (keeping its time): no near-duplicate keys.
  auto nearest = keys.end();
  for (auto k = keys.begin(); k != keys.end(); ++k)
    if (std::fabs(k->time - time) <= snap &&
        (nearest == keys.end() || std::fabs(k->time - time) < std::fabs(nearest->time - time)))
      nearest = k;
  if (nearest != keys.end()) {
    nearest->value = value;
    nearest->has_tangents = false;
    return;
  }
  auto it =
      std::lower_bound(keys.begin(), keys.end(), time, [](const Key& k, float t) { return k.time < t; });
  if (it != keys.end() && it->time == time) {
    it->value = value;
    it->has_tangents = false;
  } else
    keys.insert(it, Key{.time = time, .value = value});
}

}  // namespace wr::io
