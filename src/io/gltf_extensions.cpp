#include "gltf_extensions.h"

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

namespace wr::io::detail {

namespace {

constexpr uint32_t kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
void write_u32(std::vector<uint8_t>& out, uint32_t v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out.insert(out.end(), p, p + 4);
}

std::string supported_list() {
  std::string s;
  for (const char* name : kSupportedRequired) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

// At most this long, a value quoted in a message.
std::string quoted(const nlohmann::json& v) {
  std::string s = v.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

// A JSON number that is a whole number in [lo, hi] (JSON numbers parse as unsigned, signed or double).
bool whole_in(const nlohmann::json& v, uint64_t lo, uint64_t hi, uint64_t& out) {
  if (v.is_number_unsigned())
    out = v.get<uint64_t>();
  else if (v.is_number_integer())
    return false;  // negative
  else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!(d >= 0 && d <= 9007199254740992.0) || d != double(uint64_t(d))) return false;
    out = uint64_t(d);
  } else
    return false;
  return out >= lo && out <= hi;
}

size_t component_size(uint64_t type) {
  switch (type) {
    case 5120:
    case 5121:
      return 1;
    case 5122:
    case 5123:
      return 2;
    case 5125:
    case 5126:
      return 4;
    default:
      return 0;
  }
}

// The offsets, lengths and strides of buffer views and accessors as glTF requires them: whole numbers
// in range (no negative, fractional or 2^64-sized values, which tinygltf reads modulo 2^64 or as
// something else), byteStride in [4, 252] and a multiple of 4, and every accessor aligned to its
// component size within its view and its buffer. Each refusal names the glTF path.
Status check_layout(const nlohmann::json& j) {
  constexpr uint64_t kMax = uint64_t(1) << 53;
  auto bad = [](const std::string& where, const nlohmann::json& v, const char* what) {
    return Status::failure(Result::invalid_data, where + ": " + quoted(v) + " is " + what);
  };
  std::vector<uint64_t> view_offset, view_stride;
  if (auto views = j.find("bufferViews"); views != j.end() && views->is_array())
    for (size_t i = 0; i < views->size(); ++i) {
      const nlohmann::json& v = (*views)[i];
      const std::string where = "bufferViews[" + std::to_string(i) + "]";
      uint64_t offset = 0, length = 0, stride = 0;
      if (!v.is_object()) return Status::failure(Result::invalid_data, where + ": not an object");
      if (v.contains("byteOffset") && !whole_in(v["byteOffset"], 0, kMax, offset))
        return bad(where + ".byteOffset", v["byteOffset"], "not a byte offset (a whole number >= 0)");
      if (!v.contains("byteLength") || !whole_in(v["byteLength"], 1, kMax, length))
        return bad(where + ".byteLength", v.value("byteLength", nlohmann::json()),
                   "not a byte length (a whole number >= 1)");
      if (v.contains("byteStride") && (!whole_in(v["byteStride"], 4, 252, stride) || stride % 4))
        return bad(where + ".byteStride", v["byteStride"], "not a byte stride (a multiple of 4 in [4, 252])");
      view_offset.push_back(offset);
      view_stride.push_back(stride);
    }
  auto accessors = j.find("accessors");
  const size_t accessor_count = accessors != j.end() && accessors->is_array() ? accessors->size() : 0;
  // Every accessor a primitive names exists (tinygltf's own words had no glTF path).
  if (auto meshes = j.find("meshes"); meshes != j.end() && meshes->is_array())
    for (size_t m = 0; m < meshes->size(); ++m) {
      const nlohmann::json& mesh = (*meshes)[m];
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
        const nlohmann::json& prim = mesh["primitives"][p];
        const std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
        auto check = [&](const nlohmann::json& index, const std::string& what) {
          uint64_t a = 0;
          if (!whole_in(index, 0, kMax, a) || a >= accessor_count)
            return Status::failure(Result::invalid_data, where + "." + what + ": " + quoted(index) +
                                                             " is not an accessor (the file has " +
                                                             std::to_string(accessor_count) + ")");
          return Status{};
        };
        if (!prim.is_object()) continue;
        if (prim.contains("indices"))
          if (Status e = check(prim["indices"], "indices"); !e) return e;
        if (prim.contains("attributes") && prim["attributes"].is_object())
          for (const auto& [name, index] : prim["attributes"].items())
            if (Status e = check(index, "attributes." + name); !e) return e;
        if (prim.contains("targets") && prim["targets"].is_array())
          for (size_t t = 0; t < prim["targets"].size(); ++t)
            if (prim["targets"][t].is_object())
              for (const auto& [name, index] : prim["targets"][t].items())
                if (Status e = check(index, "targets[" + std::to_string(t) + "]." + name); !e) return e;
      }
    }
  if (accessors == j.end() || !accessors->is_array()) return {};
  for (size_t i = 0; i < accessors->size(); ++i) {
    const nlohmann::json& a = (*accessors)[i];
    const std::string where = "accessors[" + std::to_string(i) + "]";
    if (!a.is_object()) return Status::failure(Result::invalid_data, where + ": not an object");
    uint64_t type = 0, offset = 0, view = 0, count = 0;
    if (!a.contains("componentType") || !whole_in(a["componentType"], 5120, 5126, type) ||
        !component_size(type))
      return bad(where + ".componentType", a.value("componentType", nlohmann::json()),
                 "not a glTF component type");
    if (!a.contains("count") || !whole_in(a["count"], 1, kMax, count))
      return bad(where + ".count", a.value("count", nlohmann::json()), "not a count (a whole number >= 1)");
    const size_t size = component_size(type);
    if (a.contains("byteOffset")) {
      if (!whole_in(a["byteOffset"], 0, kMax, offset))
        return bad(where + ".byteOffset", a["byteOffset"], "not a byte offset (a whole number >= 0)");
      if (offset % size)
        return bad(where + ".byteOffset", a["byteOffset"],
                   ("not a multiple of the component size (" + std::to_string(size) + " bytes)").c_str());
    }
    if (a.contains("bufferView") && whole_in(a["bufferView"], 0, kMax, view) && view < view_offset.size()) {
      if ((view_offset[view] + offset) % size)
        return Status::failure(Result::invalid_data,
                               where + ": starts at byte " + std::to_string(view_offset[view] + offset) +
                                   " of its buffer, not a multiple of the component size (" +
                                   std::to_string(size) + " bytes)");
      if (view_stride[view] % size)
        return Status::failure(Result::invalid_data, where + ": bufferViews[" + std::to_string(view) +
                                                         "].byteStride " + std::to_string(view_stride[view]) +
                                                         " is not a multiple of the component size (" +
                                                         std::to_string(size) + " bytes)");
    }
    if (auto sparse = a.find("sparse"); sparse != a.end() && sparse->is_object())
      for (const char* part : {"indices", "values"})
        if (auto p = sparse->find(part); p != sparse->end() && p->is_object() && p->contains("byteOffset") &&
                                         !whole_in((*p)["byteOffset"], 0, kMax, offset))
          return bad(where + ".sparse." + part + ".byteOffset", (*p)["byteOffset"],
                     "not a byte offset (a whole number >= 0)");
  }
  return {};
}

// A URI with its percent escapes decoded ("a%20b.bin" -> "a b.bin"), as tinygltf decodes them.
std::string percent_decoded(const std::string& raw) {
  std::string uri;
  for (size_t k = 0; k < raw.size(); ++k) {
    if (raw[k] == '%' && k + 2 < raw.size() && std::isxdigit(static_cast<unsigned char>(raw[k + 1])) &&
        std::isxdigit(static_cast<unsigned char>(raw[k + 2])))
      uri += char(std::stoi(raw.substr(k + 1, 2), nullptr, 16)), k += 2;
    else
      uri += raw[k];
  }
  return uri;
}

// External URIs of buffers and images: relative paths that stay inside the glTF file's folder, unless
// WRINKLES_ALLOW_OUTSIDE_URIS=1 (an absolute path, a "file:" or other scheme, or ".." climbing above
// the folder is refused, naming the glTF path). Percent escapes are decoded first, as tinygltf does.
Status check_uris(const nlohmann::json& j) {
  const char* allow = std::getenv("WRINKLES_ALLOW_OUTSIDE_URIS");
  if (allow && std::string(allow) == "1") return {};
  for (const char* list : {"buffers", "images"}) {
    auto items = j.find(list);
    if (items == j.end() || !items->is_array()) continue;
    for (size_t i = 0; i < items->size(); ++i) {
      const nlohmann::json& item = (*items)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string raw = item["uri"].get<std::string>();
      if (raw.rfind("data:", 0) == 0) continue;
      const std::string uri = percent_decoded(raw);
      int depth = 0;
      bool outside = uri.empty() || uri[0] == '/' || uri[0] == '\\' ||
                     uri.find(':') != std::string::npos;  // absolute, a drive or a scheme
      for (size_t start = 0; !outside && start <= uri.size();) {
        const size_t slash = uri.find_first_of("/\\", start);
        const std::string part =
            uri.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
        if (part == "..")
          outside = --depth < 0;
        else if (!part.empty() && part != ".")
          ++depth;
        if (slash == std::string::npos) break;
        start = slash + 1;
      }
      if (outside)
        return Status::failure(
            Result::invalid_data,
            std::string(list) + "[" + std::to_string(i) + "].uri: " + quoted(item["uri"]) +
                " refers to a file outside the glTF file's folder (absolute, or climbing out with \"..\"); set "
                "WRINKLES_ALLOW_OUTSIDE_URIS=1 to allow it");
    }
  }
  return {};
}

// The checks and rewrites on the JSON; sets `changed` when the JSON was modified.
Status prepare_json(nlohmann::json& j, Prepared& out, bool& changed) {
  if (!j.is_object())
    return Status::failure(Result::unknown_format, "not a glTF file (the JSON is not an object)");
  if (!j.contains("asset")) {
    if (j.contains("version") && j.contains("mesh"))
      return Status::failure(
          Result::unknown_format,
          "is a wrinkles rig file, not a glTF file (its character is the file in \"mesh.file\"; `wrinkles render` and "
          "`wrinkles view` read rig files)");
    return Status::failure(Result::unknown_format, "not a glTF file (no \"asset\" object)");
  }
  if (auto it = j.find("extensionsRequired"); it != j.end() && it->is_array())
    for (const auto& e : *it) {
      if (!e.is_string()) continue;
      const std::string name = e.get<std::string>();
      if (std::none_of(std::begin(kSupportedRequired), std::end(kSupportedRequired),
                       [&](const char* s) { return name == s; }))
        return Status::failure(Result::unsupported, "requires the extension " + name +
                                                        ", which wrinkles does not support (it supports " +
                                                        supported_list() + ")");
    }
  if (Status error = check_layout(j); !error) return error;
  if (Status error = check_uris(j); !error) return error;
  // KHR_draco_mesh_compression's accessors have no bufferView, which tinygltf 2.7 refuses: point them
  // at the compressed view for now; decode_draco() gives them views of the decoded data.
  if (auto meshes = j.find("meshes"); meshes != j.end() && meshes->is_array())
    for (auto& mesh : *meshes) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (auto& prim : mesh["primitives"]) {
        if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object()) continue;
        const nlohmann::json& draco =
            prim["extensions"].value("KHR_draco_mesh_compression", nlohmann::json());
        if (!draco.is_object() || !draco.contains("bufferView") || !draco["bufferView"].is_number_unsigned())
          continue;
        auto accessors = j.find("accessors");
        if (accessors == j.end() || !accessors->is_array()) continue;
        auto point_at_view = [&](const nlohmann::json& index) {
          if (!index.is_number_unsigned() || index.get<uint64_t>() >= accessors->size()) return;
          nlohmann::json& a = (*accessors)[index.get<size_t>()];
          if (a.is_object() && !a.contains("bufferView")) {
            a["bufferView"] = draco["bufferView"];
            changed = true;
          }
        };
        if (prim.contains("indices")) point_at_view(prim["indices"]);
        if (prim.contains("attributes") && prim["attributes"].is_object())
          for (const auto& [name, index] : prim["attributes"].items())
            if (draco.contains("attributes") && draco["attributes"].is_object() &&
                draco["attributes"].contains(name))
              point_at_view(index);
      }
    }
  auto buffers = j.find("buffers");
  if (buffers == j.end() || !buffers->is_array()) return {};
  for (const nlohmann::json& b : *buffers) {
    uint64_t length = 0;
    if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string() || !b.contains("byteLength") ||
        !whole_in(b["byteLength"], 1, uint64_t(1) << 53, length))
      continue;
    const std::string raw = b["uri"].get<std::string>();
    if (raw.rfind("data:", 0) == 0) continue;
    out.buffer_lengths.emplace_back(percent_decoded(raw), length);
  }
  for (size_t i = 0; i < buffers->size(); ++i) {
    nlohmann::json& b = (*buffers)[i];
    if (!b.is_object()) continue;
    auto ext = b.find("extensions");
    if (ext == b.end() || !ext->is_object()) continue;
    auto meshopt = ext->find("EXT_meshopt_compression");
    if (meshopt == ext->end() || !meshopt->is_object()) continue;
    auto fallback = meshopt->find("fallback");
    if (fallback == meshopt->end() || !fallback->is_boolean() || !fallback->get<bool>()) continue;
    auto length = b.find("byteLength");
    if (length == b.end() || !length->is_number_unsigned())
      return Status::failure(
          Result::invalid_data,
          "buffers[" + std::to_string(i) + "]: EXT_meshopt_compression fallback buffer without a byteLength");
    out.fallback_buffers.push_back(int(i));
    out.fallback_sizes.push_back(length->get<uint64_t>());
    // One zero byte in a data URI: tinygltf loads it, decode_meshopt() sizes and fills the buffer.
    b = nlohmann::json{{"byteLength", 1}, {"uri", "data:application/octet-stream;base64,AA=="}};
    changed = true;
  }
  return {};
}

}  // namespace

Status prepare(std::span<const uint8_t> input, Prepared& out) {
  out = Prepared{};
  const bool binary = input.size() >= 4 && std::memcmp(input.data(), "glTF", 4) == 0;
  std::span<const uint8_t> json_bytes = input, bin;
  if (binary) {
    if (input.size() < 20)
      return Status::failure(Result::data_too_short,
                             "truncated: a .glb header and chunk header need 20 bytes, the file has " +
                                 std::to_string(input.size()));
    const uint32_t version = read_u32(input.data() + 4), length = read_u32(input.data() + 8);
    if (version != 2)
      return Status::failure(Result::unsupported,
                             "glTF binary version " + std::to_string(version) + " (only version 2 is read)");
    if (length > input.size())
      return Status::failure(Result::data_too_short, "truncated: the .glb header says " +
                                                         std::to_string(length) + " bytes, the file has " +
                                                         std::to_string(input.size()));
    const uint32_t json_length = read_u32(input.data() + 12), json_type = read_u32(input.data() + 16);
    if (json_type != kChunkJson)
      return Status::failure(Result::invalid_data, "the first chunk of the .glb is not JSON");
    if (uint64_t(json_length) + 20 > length)
      return Status::failure(Result::data_too_short, "truncated: the JSON chunk needs " +
                                                         std::to_string(uint64_t(json_length) + 20) +
                                                         " bytes, the file has " + std::to_string(length));
    json_bytes = input.subspan(20, json_length);
    const uint64_t bin_at = 20 + uint64_t(json_length);
    if (bin_at + 8 <= length) {
      const uint32_t bin_length = read_u32(input.data() + bin_at),
                     bin_type = read_u32(input.data() + bin_at + 4);
      if (bin_type == kChunkBin && bin_at + 8 + bin_length > length)
        return Status::failure(Result::data_too_short, "truncated: the BIN chunk needs " +
                                                           std::to_string(bin_at + 8 + bin_length) +
                                                           " bytes, the file has " + std::to_string(length));
      if (bin_type == kChunkBin) bin = input.subspan(size_t(bin_at + 8), bin_length);
    }
  }
  out.json = json_bytes;
  nlohmann::json j = nlohmann::json::parse(json_bytes.begin(), json_bytes.end(), nullptr, false);
  if (j.is_discarded())
    return Status::failure(binary ? Result::invalid_data : Result::unknown_format,
                           binary ? "the JSON chunk of the .glb is not valid JSON"
                                  : "not a glTF file (neither a .glb nor valid JSON)");
  bool changed = false;
  if (Status error = prepare_json(j, out, changed); !error) return error;
  if (!changed) {
    out.bytes.assign(input.begin(), input.end());
    return {};
  }
  out.rewritten = true;
  std::string text = j.dump();
  if (!binary) {
    out.bytes.assign(text.begin(), text.end());
    return {};
  }
  while (text.size() % 4) text.push_back(' ');
  const size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const uint64_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin_padded);
  if (total > 0x7fffffffu) return Status::failure(Result::too_large, "file too large");
  out.bytes.reserve(size_t(total));
  out.bytes.insert(out.bytes.end(), {'g', 'l', 'T', 'F'});
  write_u32(out.bytes, 2);
  write_u32(out.bytes, uint32_t(total));
  write_u32(out.bytes, uint32_t(text.size()));
  write_u32(out.bytes, kChunkJson);
  out.bytes.insert(out.bytes.end(), text.begin(), text.end());
  if (!bin.empty()) {
    write_u32(out.bytes, uint32_t(bin_padded));
    write_u32(out.bytes, kChunkBin);
    out.bytes.insert(out.bytes.end(), bin.begin(), bin.end());
    out.bytes.resize(size_t(total), 0);
  }
  return {};
}

namespace {

// What a property must hold, as glTF's schema says.
enum class Kind { index, count, number, boolean, string, object, array, index_array, number_array };

struct Rule {
  const char* property;
  Kind kind;
  bool required;
};

// The properties of each kind of object that wrinkles reads or tinygltf checks, by the path of the
// object's kind ("accessors", "meshes.primitives", "animations.channels.target").
struct ObjectRules {
  const char* kind;
  std::vector<Rule> rules;
};

const std::vector<ObjectRules>& object_rules() {
  using K = Kind;
  static const std::vector<ObjectRules> rules = {
      {"accessors",
       {{"bufferView", K::index, false},
        {"byteOffset", K::index, false},
        {"componentType", K::index, true},
        {"normalized", K::boolean, false},
        {"count", K::count, true},
        {"type", K::string, true},
        {"min", K::number_array, false},
        {"max", K::number_array, false},
        {"sparse", K::object, false}}},
      {"accessors.sparse",
       {{"count", K::count, true}, {"indices", K::object, true}, {"values", K::object, true}}},
      {"accessors.sparse.indices",
       {{"bufferView", K::index, true}, {"byteOffset", K::index, false}, {"componentType", K::index, true}}},
      {"accessors.sparse.values", {{"bufferView", K::index, true}, {"byteOffset", K::index, false}}},
      {"animations", {{"channels", K::array, true}, {"samplers", K::array, true}}},
      {"animations.channels", {{"sampler", K::index, true}, {"target", K::object, true}}},
      {"animations.channels.target", {{"node", K::index, false}, {"path", K::string, true}}},
      {"animations.samplers",
       {{"input", K::index, true}, {"output", K::index, true}, {"interpolation", K::string, false}}},
      {"buffers", {{"uri", K::string, false}, {"byteLength", K::count, true}}},
      {"bufferViews",
       {{"buffer", K::index, true},
        {"byteOffset", K::index, false},
        {"byteLength", K::count, true},
        {"byteStride", K::index, false},
        {"target", K::index, false}}},
      {"cameras", {{"type", K::string, true}}},
      {"images",
       {{"uri", K::string, false}, {"mimeType", K::string, false}, {"bufferView", K::index, false}}},
      {"materials",
       {{"pbrMetallicRoughness", K::object, false},
        {"normalTexture", K::object, false},
        {"occlusionTexture", K::object, false},
        {"emissiveTexture", K::object, false},
        {"emissiveFactor", K::number_array, false},
        {"alphaMode", K::string, false},
        {"alphaCutoff", K::number, false},
        {"doubleSided", K::boolean, false}}},
      {"materials.pbrMetallicRoughness",
       {{"baseColorFactor", K::number_array, false},
        {"baseColorTexture", K::object, false},
        {"metallicFactor", K::number, false},
        {"roughnessFactor", K::number, false},
        {"metallicRoughnessTexture", K::object, false}}},
      {"materials.pbrMetallicRoughness.baseColorTexture",
       {{"index", K::index, true}, {"texCoord", K::index, false}}},
      {"materials.pbrMetallicRoughness.metallicRoughnessTexture",
       {{"index", K::index, true}, {"texCoord", K::index, false}}},
      {"materials.normalTexture",
       {{"index", K::index, true}, {"texCoord", K::index, false}, {"scale", K::number, false}}},
      {"materials.occlusionTexture",
       {{"index", K::index, true}, {"texCoord", K::index, false}, {"strength", K::number, false}}},
      {"materials.emissiveTexture", {{"index", K::index, true}, {"texCoord", K::index, false}}},
      {"meshes", {{"primitives", K::array, true}, {"weights", K::number_array, false}}},
      {"meshes.primitives",
       {{"attributes", K::object, true},
        {"indices", K::index, false},
        {"material", K::index, false},
        {"mode", K::index, false},
        {"targets", K::array, false}}},
      {"nodes",
       {{"camera", K::index, false},
        {"children", K::index_array, false},
        {"skin", K::index, false},
        {"matrix", K::number_array, false},
        {"mesh", K::index, false},
        {"rotation", K::number_array, false},
        {"scale", K::number_array, false},
        {"translation", K::number_array, false},
        {"weights", K::number_array, false}}},
      {"samplers",
       {{"magFilter", K::index, false},
        {"minFilter", K::index, false},
        {"wrapS", K::index, false},
        {"wrapT", K::index, false}}},
      {"scenes", {{"nodes", K::index_array, false}}},
      {"skins",
       {{"inverseBindMatrices", K::index, false},
        {"skeleton", K::index, false},
        {"joints", K::index_array, true}}},
      {"textures", {{"sampler", K::index, false}, {"source", K::index, false}}},
  };
  return rules;
}

const ObjectRules* rules_for(const std::string& kind) {
  for (const ObjectRules& r : object_rules())
    if (kind == r.kind) return &r;
  return nullptr;
}

bool holds(const nlohmann::json& v, Kind kind) {
  uint64_t whole = 0;
  switch (kind) {
    case Kind::index:
      return whole_in(v, 0, uint64_t(1) << 53, whole);
    case Kind::count:
      return whole_in(v, 1, uint64_t(1) << 53, whole);
    case Kind::number:
      return v.is_number();
    case Kind::boolean:
      return v.is_boolean();
    case Kind::string:
      return v.is_string();
    case Kind::object:
      return v.is_object();
    case Kind::array:
      return v.is_array();
    case Kind::index_array:
      return v.is_array() &&
             std::all_of(v.begin(), v.end(), [](const nlohmann::json& e) { return holds(e, Kind::index); });
    case Kind::number_array:
      return v.is_array() &&
             std::all_of(v.begin(), v.end(), [](const nlohmann::json& e) { return e.is_number(); });
  }
  return false;
}

const char* described(Kind kind) {
  switch (kind) {
    case Kind::index:
      return "an index (a whole number >= 0)";
    case Kind::count:
      return "a count (a whole number >= 1)";
    case Kind::number:
      return "a number";
    case Kind::boolean:
      return "true or false";
    case Kind::string:
      return "a string";
    case Kind::object:
      return "an object";
    case Kind::array:
      return "an array";
    case Kind::index_array:
      return "an array of indices";
    case Kind::number_array:
      return "an array of numbers";
  }
  return "";
}

// The first rule `o` (an object of kind `kind` at `where`) breaks, or of the objects inside it; "" if none.
std::string first_broken(const nlohmann::json& o, const std::string& kind, const std::string& where) {
  if (!o.is_object()) return where + ": " + quoted(o) + " is not an object";
  const ObjectRules* rules = rules_for(kind);
  if (!rules) return {};
  for (const Rule& rule : rules->rules) {
    const auto it = o.find(rule.property);
    const std::string at = where + "." + rule.property;
    if (it == o.end()) {
      if (rule.required) return at + ": missing (glTF requires " + described(rule.kind) + ")";
      continue;
    }
    if (!holds(*it, rule.kind)) return at + ": " + quoted(*it) + " is not " + described(rule.kind);
    const std::string inner = kind + "." + rule.property;
    if (rule.kind == Kind::object) {
      if (std::string broken = first_broken(*it, inner, at); !broken.empty()) return broken;
    } else if (rule.kind == Kind::array && rules_for(inner)) {
      for (size_t i = 0; i < it->size(); ++i)
        if (std::string broken = first_broken((*it)[i], inner, at + "[" + std::to_string(i) + "]");
            !broken.empty())
          return broken;
    }
  }
  if (kind == "accessors") {
    static const char* const types[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
    const std::string type = o["type"].get<std::string>();
    if (std::none_of(std::begin(types), std::end(types), [&](const char* t) { return type == t; }))
      return where + ".type: " + quoted(o["type"]) +
             " is not an accessor type (SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4)";
  }
  return {};
}

// tinygltf's "File not found : NAME": the buffer or image whose URI names it.
std::string missing_file(const nlohmann::json& j, const std::string& tinygltf_error) {
  const std::string prefix = "File not found : ";
  const size_t at = tinygltf_error.find(prefix);
  if (at == std::string::npos) return {};
  std::string name = tinygltf_error.substr(at + prefix.size());
  name = name.substr(0, name.find_first_of("\n;"));
  while (!name.empty() && name.back() == ' ') name.pop_back();
  for (const char* list : {"buffers", "images"}) {
    auto items = j.find(list);
    if (items == j.end() || !items->is_array()) continue;
    for (size_t i = 0; i < items->size(); ++i) {
      const nlohmann::json& item = (*items)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = percent_decoded(item["uri"].get<std::string>());
      if (!uri.empty() && name.size() >= uri.size() &&
          name.compare(name.size() - uri.size(), uri.size(), uri) == 0)
        return std::string(list) + "[" + std::to_string(i) + "].uri: " + quoted(item["uri"]) +
               " names a file that does not exist beside the glTF file";
    }
  }
  return {};
}

}  // namespace

std::string explain_refusal(std::span<const uint8_t> json, const std::string& tinygltf_error) {
  const nlohmann::json j = nlohmann::json::parse(json.begin(), json.end(), nullptr, false);
  if (!j.is_object()) return {};
  if (auto asset = j.find("asset"); asset != j.end() && !asset->is_object())
    return "asset: " + quoted(*asset) + " is not an object";
  if (auto asset = j.find("asset");
      asset != j.end() && !(asset->contains("version") && (*asset)["version"].is_string()))
    return "asset.version: missing or not a string (glTF requires it)";
  if (auto scene = j.find("scene"); scene != j.end() && !holds(*scene, Kind::index))
    return "scene: " + quoted(*scene) + " is not " + described(Kind::index);
  for (const char* list : {"buffers", "bufferViews", "accessors", "images", "textures", "samplers",
                           "materials", "meshes", "nodes", "skins", "animations", "cameras", "scenes"}) {
    const auto items = j.find(list);
    if (items == j.end()) continue;
    if (!items->is_array()) return std::string(list) + ": " + quoted(*items) + " is not an array";
    for (size_t i = 0; i < items->size(); ++i)
      if (std::string broken =
              first_broken((*items)[i], list, std::string(list) + "[" + std::to_string(i) + "]");
          !broken.empty())
        return broken;
  }
  if (tinygltf_error.find("'uri' is missing from non binary") != std::string::npos)
    if (auto buffers = j.find("buffers"); buffers != j.end())
      for (size_t i = 0; i < buffers->size(); ++i)
        if (!(*buffers)[i].contains("uri"))
          return "buffers[" + std::to_string(i) +
                 "].uri: missing (only the first buffer of a .glb may go without one)";
  return missing_file(j, tinygltf_error);
}

Status decode_meshopt(tinygltf::Model& model, const Prepared& prepared) {
  if (prepared.fallback_buffers.empty()) return {};
  // What the compressed bytes can justify: the other buffers' sizes.
  uint64_t source_bytes = 0, fallback_bytes = 0;
  for (size_t b = 0; b < model.buffers.size(); ++b)
    if (std::find(prepared.fallback_buffers.begin(), prepared.fallback_buffers.end(), int(b)) ==
        prepared.fallback_buffers.end())
      source_bytes += model.buffers[b].data.size();
  for (uint64_t s : prepared.fallback_sizes) fallback_bytes += s;
  const uint64_t limit = std::min(kMaxDecodedBytes, kMeshoptExpansion * source_bytes + (uint64_t(1) << 20));
  if (fallback_bytes > limit)
    return Status::failure(Result::too_large, "EXT_meshopt_compression: the fallback buffers claim " +
                                                  std::to_string(fallback_bytes) + " bytes, more than " +
                                                  std::to_string(limit) + " (" +
                                                  std::to_string(kMeshoptExpansion) +
                                                  " times the compressed data, the limit)");
  for (size_t k = 0; k < prepared.fallback_buffers.size(); ++k) {
    const size_t b = size_t(prepared.fallback_buffers[k]);
    if (b >= model.buffers.size())
      return Status::failure(Result::invalid_data, "EXT_meshopt_compression: buffer " + std::to_string(b) +
                                                       " missing after parsing");
    model.buffers[b].data.assign(size_t(prepared.fallback_sizes[k]), 0);
  }
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    tinygltf::BufferView& bv = model.bufferViews[i];
    const auto ext = bv.extensions.find("EXT_meshopt_compression");
    if (ext == bv.extensions.end()) continue;
    const std::string where = "bufferViews[" + std::to_string(i) + "]: EXT_meshopt_compression";
    if (std::find(prepared.fallback_buffers.begin(), prepared.fallback_buffers.end(), bv.buffer) ==
        prepared.fallback_buffers.end())
      continue;  // the view's own buffer holds the data uncompressed: nothing to decode
    const tinygltf::Value& e = ext->second;
    auto number = [&](const char* key, double fallback) {
      const tinygltf::Value& v = e.Get(key);
      return v.IsNumber() || v.IsInt() || v.IsReal() ? v.GetNumberAsDouble() : fallback;
    };
    auto text = [&](const char* key, const char* fallback) {
      const tinygltf::Value& v = e.Get(key);
      return v.IsString() ? v.Get<std::string>() : std::string(fallback);
    };
    const double source = number("buffer", -1), offset = number("byteOffset", 0),
                 length = number("byteLength", -1), stride = number("byteStride", -1),
                 count = number("count", -1);
    const std::string mode = text("mode", ""), filter = text("filter", "NONE");
    if (!(source >= 0 && source < double(model.buffers.size())) || !(offset >= 0) || !(length >= 0) ||
        !(stride >= 1 && stride <= 256) || !(count >= 0))
      return Status::failure(
          Result::invalid_data,
          where + ": buffer, byteOffset, byteLength, byteStride or count missing or out of range");
    const std::vector<unsigned char>& src = model.buffers[size_t(source)].data;
    if (offset > double(src.size()) || length > double(src.size()) - offset)
      return Status::failure(Result::invalid_data, where + ": the compressed bytes lie outside buffer " +
                                                       std::to_string(size_t(source)));
    std::vector<unsigned char>& dst = model.buffers[size_t(bv.buffer)].data;
    const double bytes = count * stride;
    if (bytes > double(bv.byteLength) || double(bv.byteOffset) > double(dst.size()) ||
        bytes > double(dst.size() - bv.byteOffset))
      return Status::failure(Result::invalid_data, where + ": " + std::to_string(uint64_t(count)) + " x " +
                                                       std::to_string(uint64_t(stride)) +
                                                       " decoded bytes do not fit in the view");
    unsigned char* out = dst.data() + bv.byteOffset;
    const unsigned char* in = src.data() + size_t(offset);
    const size_t n = size_t(count), size = size_t(stride), in_size = size_t(length);
    int rc = -1;
    if (mode == "ATTRIBUTES") {
      if (size % 4)
        return Status::failure(Result::invalid_data,
                               where + ": byteStride must be a multiple of 4 for ATTRIBUTES");
      rc = meshopt_decodeVertexBuffer(out, n, size, in, in_size);
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (size != 2 && size != 4)
        return Status::failure(Result::invalid_data, where + ": byteStride must be 2 or 4 for " + mode);
      if (mode == "TRIANGLES" && n % 3)
        return Status::failure(Result::invalid_data, where + ": TRIANGLES count is not a multiple of 3");
      rc = mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(out, n, size, in, in_size)
                               : meshopt_decodeIndexSequence(out, n, size, in, in_size);
    } else {
      return Status::failure(Result::invalid_data, where + ": unknown mode \"" + mode + "\"");
    }
    if (rc != 0)
      return Status::failure(
          Result::invalid_data,
          where + ": the compressed data is malformed (meshopt error " + std::to_string(rc) + ")");
    if (filter == "NONE") continue;
    if (mode != "ATTRIBUTES")
      return Status::failure(Result::invalid_data, where + ": filter " + filter + " on " + mode);
    if (filter == "OCTAHEDRAL") {
      if (size != 4 && size != 8)
        return Status::failure(Result::invalid_data, where + ": OCTAHEDRAL needs byteStride 4 or 8");
      meshopt_decodeFilterOct(out, n, size);
    } else if (filter == "QUATERNION") {
      if (size != 8) return Status::failure(Result::invalid_data, where + ": QUATERNION needs byteStride 8");
      meshopt_decodeFilterQuat(out, n, size);
    } else if (filter == "EXPONENTIAL") {
      meshopt_decodeFilterExp(out, n, size);
    } else {
      return Status::failure(Result::invalid_data, where + ": unknown filter \"" + filter + "\"");
    }
  }
  return {};
}

}  // namespace wr::io::detail
