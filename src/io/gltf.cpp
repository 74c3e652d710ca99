// glTF 2.0 import: tinygltf parses the JSON and loads buffers; everything it does not check (accessor
// bounds, index ranges, node cycles, finiteness) is checked here, once, with messages that name the
// file and the glTF path of the problem.
#include "wrinkles/io/gltf.h"

#include "gltf_extensions.h"
#include "text.h"

#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <span>
#include <sstream>

namespace wr::io {

namespace {

struct Failure {
  Status status;
};

// A problem in the file: Result::invalid_data unless the caller says what kind.
[[noreturn]] void fail(const std::string& message, Result code = Result::invalid_data) {
  throw Failure{Status::failure(code, message)};
}
[[noreturn]] void fail(Status status) { throw Failure{std::move(status)}; }

std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n') c = ';';
  return s;
}

// Keeps images as their encoded bytes; decoding is the image reader's business (io/png.h). Images in
// a bufferView are left alone here: tinygltf 2.7 hands over the view's bytes without checking that
// the view lies inside its buffer (found by fuzz/gltf_fuzz.cpp), so convert() reads them itself.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->as_is = true;
  if (image->bufferView >= 0 || size < 0) return true;
  image->image.assign(bytes, bytes + size);
  return true;
}

int components_of(int type) {
  const int n = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
  return n;
}

// The bytes of one accessor element group, checked against its buffer.
struct View {
  const uint8_t* base = nullptr;
  size_t stride = 0;
};

View checked_view(const tinygltf::Model& m, int buffer_view, size_t byte_offset, size_t count,
                  size_t element_size, const std::string& where) {
  if (buffer_view < 0 || size_t(buffer_view) >= m.bufferViews.size())
    fail(where + ": bufferView " + std::to_string(buffer_view) + " out of range");
  const tinygltf::BufferView& bv = m.bufferViews[size_t(buffer_view)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size())
    fail(where + ": buffer " + std::to_string(bv.buffer) + " out of range");
  const tinygltf::Buffer& buffer = m.buffers[size_t(bv.buffer)];
  if (bv.byteOffset > buffer.data.size() || bv.byteLength > buffer.data.size() - bv.byteOffset)
    fail(where + ": bufferView " + std::to_string(buffer_view) + " lies outside its buffer (" +
         std::to_string(buffer.data.size()) + " bytes)");
  const size_t stride = bv.byteStride ? bv.byteStride : element_size;
  if (stride < element_size)
    fail(where + ": byteStride " + std::to_string(stride) + " is smaller than an element");
  if (count > 0 && (byte_offset > bv.byteLength || (count - 1) > (bv.byteLength - byte_offset) / stride ||
                    (count - 1) * stride + element_size > bv.byteLength - byte_offset))
    fail(where + ": " + std::to_string(count) + " elements do not fit in bufferView " +
         std::to_string(buffer_view));
  return {buffer.data.data() + bv.byteOffset + byte_offset, stride};
}

// Values a file asks for without storing them (accessors without a buffer view, morph targets without
// POSITION) are limited per load to kMaxUnstoredValues; load_gltf_with() resets the count.
thread_local uint64_t unstored_values = 0;

void spend_unstored(uint64_t values, const std::string& where) {
  unstored_values += values;
  if (unstored_values > kMaxUnstoredValues)
    fail(where + ": the file asks for more than " + std::to_string(kMaxUnstoredValues) +
             " values that it does not store (accessors without a bufferView), the limit",
         Result::too_large);
}

double component_value(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = double(int8_t(*p));
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? double(*p) / 255.0 : double(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(double(v) / 32767.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? double(v) / 65535.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
  }
  return 0.0;
}

// Reads accessor `index` as doubles, `components` per element (its type must have that many), with
// sparse substitution. `what` names it in messages ("meshes[0].primitives[1].attributes.POSITION").
std::vector<double> read_accessor(const tinygltf::Model& m, int index, int components,
                                  const std::string& what, const std::string& where_prefix = "") {
  if (index < 0 || size_t(index) >= m.accessors.size())
    fail(what + ": accessor " + std::to_string(index) + " out of range");
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const std::string where = where_prefix + "accessors[" + std::to_string(index) + "] (" + what + ")";
  if (components_of(a.type) != components)
    fail(where + ": has " + std::to_string(components_of(a.type)) + " components, expected " +
         std::to_string(components));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (csize <= 0) fail(where + ": unknown componentType " + std::to_string(a.componentType));
  if (a.count > (size_t(1) << 28))
    fail(where + ": count " + std::to_string(a.count) + " is too large", Result::too_large);
  const size_t element = size_t(csize) * size_t(components);
  // Bounded loading (docs/conventions.md): an accessor with a buffer view is checked against its bytes
  // before anything is allocated; one without (zeros, maybe sparse) spends the file's budget of
  // values that it does not store.
  View v;
  if (a.bufferView >= 0)
    v = checked_view(m, a.bufferView, a.byteOffset, a.count, element, where);
  else
    spend_unstored(a.count * size_t(components), where);
  std::vector<double> out(a.count * size_t(components), 0.0);
  if (a.bufferView >= 0) {
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < components; ++c)
        out[i * size_t(components) + size_t(c)] =
            component_value(v.base + i * v.stride + size_t(c) * size_t(csize), a.componentType, a.normalized);
  }
  if (a.sparse.isSparse) {
    const size_t n = size_t(std::max(0, a.sparse.count));
    const int isize =
        tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.sparse.indices.componentType));
    if (isize <= 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(where + ": bad sparse index type");
    const View iv =
        checked_view(m, a.sparse.indices.bufferView, size_t(std::max(0, a.sparse.indices.byteOffset)), n,
                     size_t(isize), where + ".sparse.indices");
    const View vv =
        checked_view(m, a.sparse.values.bufferView, size_t(std::max(0, a.sparse.values.byteOffset)), n,
                     element, where + ".sparse.values");
    for (size_t k = 0; k < n; ++k) {
      const double target =
          component_value(iv.base + k * size_t(isize), a.sparse.indices.componentType, false);
      if (!(target >= 0 && target < double(a.count)))
        fail(where + ": sparse index " + std::to_string(uint64_t(target)) + " out of range");
      for (int c = 0; c < components; ++c)
        out[size_t(target) * size_t(components) + size_t(c)] =
            component_value(vv.base + k * element + size_t(c) * size_t(csize), a.componentType, a.normalized);
    }
  }
  for (double x : out)
    if (!std::isfinite(x)) fail(where + ": holds NaN or Inf values");
  return out;
}

std::vector<float> to_floats(const std::vector<double>& d) { return {d.begin(), d.end()}; }

AnimationPath parse_path(const std::string& s, bool& ok) {
  ok = true;
  if (s == "translation") return AnimationPath::translation;
  if (s == "rotation") return AnimationPath::rotation;
  if (s == "scale") return AnimationPath::scale;
  if (s == "weights") return AnimationPath::weights;
  ok = false;
  return AnimationPath::translation;
}

// What the readers of one primitive share: the file, the primitive, where it is, what it becomes.
struct PrimitiveSource {
  const tinygltf::Model& m;
  const tinygltf::Primitive& p;
  const std::string& where;
  Primitive& out;
  std::vector<std::string>& warnings;

  int attribute(const char* name) const {
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  }
  // The attribute `name` into dst, checked to have one element per vertex; false if absent.
  bool read_matching(const char* name, int components, std::vector<float>& dst) const {
    const int a = attribute(name);
    if (a < 0) return false;
    dst = to_floats(read_accessor(m, a, components, where + ".attributes." + name));
    if (dst.size() != size_t(out.vertex_count) * size_t(components))
      fail(where + ".attributes." + name + ": " + std::to_string(dst.size() / size_t(components)) +
           " elements, but POSITION has " + std::to_string(out.vertex_count));
    return true;
  }
};

// NORMAL, TANGENT, the UVs, COLOR_0 (RGB gets alpha 1) and _WRINKLE_BIAS (clamped to [-1, 1]).
void read_attributes(const PrimitiveSource& s) {
  Primitive& out = s.out;
  const tinygltf::Model& m = s.m;
  const std::string& where = s.where;
  std::vector<std::string>& warnings = s.warnings;
  s.read_matching("NORMAL", 3, out.normals);
  s.read_matching("TANGENT", 4, out.tangents);
  s.read_matching("TEXCOORD_0", 2, out.uv0);
  s.read_matching("TEXCOORD_1", 2, out.uv1);
  if (s.attribute("COLOR_0") >= 0) {
    const int a = s.attribute("COLOR_0");
    const int n =
        components_of(m.accessors.size() > size_t(a) ? m.accessors[size_t(a)].type : TINYGLTF_TYPE_VEC4);
    std::vector<float> c;
    s.read_matching("COLOR_0", n == 3 ? 3 : 4, c);
    if (n == 3) {
      out.color0.resize(size_t(out.vertex_count) * 4);
      for (size_t v = 0; v < out.vertex_count; ++v)
        out.color0[4 * v] = c[3 * v], out.color0[4 * v + 1] = c[3 * v + 1],
                       out.color0[4 * v + 2] = c[3 * v + 2], out.color0[4 * v + 3] = 1;
    } else {
      out.color0 = std::move(c);
    }
  }
  if (s.read_matching("_WRINKLE_BIAS", 1, out.wrinkle_bias)) {
    size_t clamped = 0;
    for (float& b : out.wrinkle_bias)
      if (b < -1 || b > 1) {
        b = std::clamp(b, -1.0f, 1.0f);
        ++clamped;
      }
    if (clamped)
      warnings.push_back(where + ": " + std::to_string(clamped) +
                         " _WRINKLE_BIAS values outside [-1, 1] clamped");
  }
}

// Skin influences: JOINTS_0/WEIGHTS_0 and optionally JOINTS_1/WEIGHTS_1, weights normalised to sum 1.
void read_skin(const PrimitiveSource& s) {
  Primitive& out = s.out;
  const tinygltf::Model& m = s.m;
  const std::string& where = s.where;
  std::vector<std::string>& warnings = s.warnings;
  for (int set = 0; set < 2; ++set) {
    const std::string j = "JOINTS_" + std::to_string(set), w = "WEIGHTS_" + std::to_string(set);
    if (s.attribute(j.c_str()) < 0 && s.attribute(w.c_str()) < 0) break;
    if (s.attribute(j.c_str()) < 0 || s.attribute(w.c_str()) < 0)
      fail(where + ": " + j + " and " + w + " must come together");
    const int ja = s.attribute(j.c_str());
    const int jt = m.accessors.size() > size_t(ja) ? m.accessors[size_t(ja)].componentType : -1;
    if (jt != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && jt != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
      fail(where + ".attributes." + j + ": joints must be unsigned bytes or shorts");
    std::vector<float> joints, weights;
    s.read_matching(j.c_str(), 4, joints);
    s.read_matching(w.c_str(), 4, weights);
    out.influences += 4;
    std::vector<uint16_t> merged_j(size_t(out.vertex_count) * out.influences);
    std::vector<float> merged_w(merged_j.size());
    for (size_t v = 0; v < out.vertex_count; ++v) {
      for (uint32_t k = 0; k < out.influences; ++k) {
        const bool old = k < out.influences - 4;
        merged_j[v * out.influences + k] = old ? out.joints[v * (out.influences - 4) + k]
                                               : uint16_t(joints[4 * v + (k - (out.influences - 4))]);
        merged_w[v * out.influences + k] =
            old ? out.weights[v * (out.influences - 4) + k] : weights[4 * v + (k - (out.influences - 4))];
      }
    }
    out.joints = std::move(merged_j);
    out.weights = std::move(merged_w);
  }
  if (out.influences) {
    size_t renormalised = 0, empty = 0;
    for (size_t v = 0; v < out.vertex_count; ++v) {
      float* w = &out.weights[v * out.influences];
      double sum = 0;
      for (uint32_t k = 0; k < out.influences; ++k) {
        if (w[k] < 0) w[k] = 0;
        sum += w[k];
      }
      if (sum <= 0) {
        w[0] = 1;  // a vertex with no influence follows its first listed joint
        ++empty;
        continue;
      }
      // Always normalised, as glTF asks and engines do: quantized weights (8 or 16 bits) are off by up
      // to about 1e-3, which moves a skinned position by that fraction of its distance from the joint.
      for (uint32_t k = 0; k < out.influences; ++k) w[k] = float(w[k] / sum);
      renormalised += std::fabs(sum - 1.0) > 1e-2;  // worth a word
    }
    if (renormalised)
      warnings.push_back(where + ": skin weights of " + std::to_string(renormalised) +
                         " vertices summed to more than 1e-2 away from 1; renormalised");
    if (empty)
      warnings.push_back(where + ": " + std::to_string(empty) +
                         " vertices had no skin weight; they follow their first joint");
  }
}

// Morph targets (positions only matter for areas).
void read_morphs(const PrimitiveSource& s) {
  Primitive& out = s.out;
  const tinygltf::Model& m = s.m;
  const tinygltf::Primitive& p = s.p;
  const std::string& where = s.where;
  for (size_t t = 0; t < p.targets.size(); ++t) {
    auto it = p.targets[t].find("POSITION");
    if (it == p.targets[t].end())
      spend_unstored(uint64_t(out.vertex_count) * 3, where + ".targets[" + std::to_string(t) + "]");
    std::vector<float> delta(size_t(out.vertex_count) * 3, 0.0f);
    if (it != p.targets[t].end()) {
      delta =
          to_floats(read_accessor(m, it->second, 3, where + ".targets[" + std::to_string(t) + "].POSITION"));
      if (delta.size() != size_t(out.vertex_count) * 3)
        fail(where + ".targets[" + std::to_string(t) + "].POSITION: count differs from POSITION");
    }
    out.morph_positions.push_back(std::move(delta));
  }
}

// Indices, as a triangle list (strips and fans unrolled).
void read_indices(const PrimitiveSource& s) {
  Primitive& out = s.out;
  const tinygltf::Model& m = s.m;
  const tinygltf::Primitive& p = s.p;
  const std::string& where = s.where;
  std::vector<std::string>& warnings = s.warnings;
  std::vector<uint32_t> idx;
  if (p.indices >= 0) {
    const int it = m.accessors.size() > size_t(p.indices) ? m.accessors[size_t(p.indices)].componentType : -1;
    if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(where + ".indices: indices must be unsigned integers");
    for (double v : read_accessor(m, p.indices, 1, where + ".indices")) {
      if (v >= double(out.vertex_count))
        fail(where + ".indices: index " + std::to_string(uint64_t(v)) + " out of range (" +
             std::to_string(out.vertex_count) + " vertices)");
      idx.push_back(uint32_t(v));
    }
  } else {
    idx.resize(out.vertex_count);
    for (uint32_t i = 0; i < out.vertex_count; ++i) idx[i] = i;
  }
  if (p.mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3)
      warnings.push_back(where + ": " + std::to_string(idx.size() % 3) + " trailing indices ignored");
    idx.resize(idx.size() / 3 * 3);
    out.indices = std::move(idx);
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i) {
      if (i % 2 == 0)
        out.indices.insert(out.indices.end(), {idx[i], idx[i + 1], idx[i + 2]});
      else
        out.indices.insert(out.indices.end(), {idx[i + 1], idx[i], idx[i + 2]});
    }
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < idx.size(); ++i)
      out.indices.insert(out.indices.end(), {idx[0], idx[i], idx[i + 1]});
  }
}

void convert_primitive(const tinygltf::Model& m, const tinygltf::Primitive& p, const std::string& where,
                       Primitive& out, std::vector<std::string>& warnings) {
  const PrimitiveSource s{m, p, where, out, warnings};
  const int position = s.attribute("POSITION");
  if (position < 0) fail(where + ": has no POSITION attribute");
  out.positions = to_floats(read_accessor(m, position, 3, where + ".attributes.POSITION"));
  out.vertex_count = uint32_t(out.positions.size() / 3);
  out.material = p.material;
  out.mode = p.mode;
  read_attributes(s);
  read_skin(s);
  read_morphs(s);
  read_indices(s);
}

// External files (buffer and image URIs), read by tinygltf through these callbacks: only regular files
// inside the glTF file's own folder (an absolute URI, or one that climbs out with "..", is refused
// unless WRINKLES_ALLOW_OUTSIDE_URIS=1), and not FIFOs, devices or folders (which would block or
// mislead), each with its real cause; all uses together at most kMaxExternalBytes.
constexpr uint64_t kMaxExternalBytes = uint64_t(4) << 30;
struct ExternalFiles {
  std::string base_dir;
  uint64_t bytes;
  std::map<std::filesystem::path, uint64_t>
      lengths;  // each buffer file's smallest byteLength (5,000 buffers: no quadratic scan)
};

bool external_exists(const std::string& path, void*) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 || errno != ENOENT;  // the reader says why it cannot be read
}

bool refuse(std::string* err, std::string why) {
  if (err) *err = std::move(why);
  return false;
}

bool read_external(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto& files = *static_cast<ExternalFiles*>(user);
  namespace fs = std::filesystem;
  fs::path base = fs::absolute(files.base_dir).lexically_normal();
  if (base.filename().empty()) base = base.parent_path();  // "dir/" and "dir/." name dir
  const fs::path file = fs::absolute(path).lexically_normal();
  const auto [b, f] = std::mismatch(base.begin(), base.end(), file.begin(), file.end());
  const char* allow = std::getenv("WRINKLES_ALLOW_OUTSIDE_URIS");
  if (b != base.end() && !(allow && std::string(allow) == "1")) {
    if (err)
      *err =
          "refers to a file outside the glTF file's folder (absolute, or climbing out with \"..\"); set WRINKLES_ALLOW_OUTSIDE_URIS=1 to allow it";
    return false;
  }
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return refuse(err, std::strerror(errno));
  const char* kind = S_ISDIR(st.st_mode)                          ? "a folder"
                     : S_ISFIFO(st.st_mode)                       ? "a FIFO (named pipe)"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                     : S_ISSOCK(st.st_mode)                       ? "a socket"
                                                                  : nullptr;
  if (kind) return refuse(err, std::string("is ") + kind + ", not a file");
  uint64_t size = uint64_t(st.st_size);
  if (const auto it = files.lengths.find(file); it != files.lengths.end() && it->second < size)
    size = it->second;  // read up to its byteLength
  files.bytes += size;
  if (files.bytes > kMaxExternalBytes)
    return refuse(err, "the external files add up to more than " + std::to_string(kMaxExternalBytes >> 20) +
                           " MiB (each use of a file counts)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse(err, std::strerror(errno));
  out->resize(size_t(size));
  if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(out->size())))
    return refuse(err, "read error (" + std::string(std::strerror(errno)) + ")");
  return true;
}

// Parses .glb (by its magic) or .gltf bytes; external files resolve against base_dir.
void load_model_memory(std::span<const uint8_t> input, const std::string& base_dir, tinygltf::Model& model) {
  if (input.empty()) fail("empty file", Result::data_too_short);
  if (input.size() > 0x7fffffff) fail("file too large", Result::too_large);
  // Required extensions, .glb chunk sizes and meshopt fallback buffers first (gltf_extensions.h).
  detail::Prepared prepared;
  if (Status error = detail::prepare(input, prepared); !error) fail(std::move(error));
  const std::vector<uint8_t>& bytes = prepared.bytes;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, nullptr);
  ExternalFiles files{base_dir, 0, {}};
  for (const auto& [uri, length] : prepared.buffer_lengths) {
    auto [it, fresh] = files.lengths.emplace(
        std::filesystem::absolute(std::filesystem::path(base_dir) / uri).lexically_normal(), length);
    if (!fresh) it->second = std::min(it->second, length);
  }
  loader.SetFsCallbacks({external_exists, tinygltf::ExpandFilePath, read_external, nullptr, &files});
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  const bool ok =
      binary
          ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir)
          : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                       unsigned(bytes.size()), base_dir);
  if (!ok) {
    // tinygltf's words name no glTF path: say where the file breaks glTF's rules when that can be found.
    if (std::string where = detail::explain_refusal(prepared.json, err); !where.empty()) fail(where);
    fail(err.empty() ? "not a valid glTF file" : one_line(err));
  }
  if (Status error = detail::decode_meshopt(model, prepared); !error) fail(std::move(error));
  if (Status error = detail::decode_draco(model); !error) fail(std::move(error));
}

void load_model(const std::string& path, tinygltf::Model& model) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail("is a folder, not a glTF file", Result::io_error);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open (" + std::string(std::strerror(errno)) + ")", Result::file_not_found);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  if (bytes.empty()) fail("empty file", Result::data_too_short);
  const size_t slash = path.find_last_of('/');
  load_model_memory(bytes, slash == std::string::npos ? std::string(".") : path.substr(0, slash), model);
}

void convert(const tinygltf::Model& m, Scene& scene,
             const LoadOptions& options);  // below: everything tinygltf does not check

// Parses with `parse`, converts and validates; every failure becomes "NAME: cause".
template <class Parse>
Status load_gltf_with(const std::string& name, Scene& scene, const LoadOptions& options, Parse&& parse) {
  scene = Scene{};
  scene.path = name;
  unstored_values = 0;
  try {
    tinygltf::Model m;
    parse(m);
    convert(m, scene, options);
    for (std::string& w : scene.warnings) w = detail::printable(w);
  } catch (const Failure& f) {
    scene = Scene{};
    return Status::failure(f.status.code,
                           detail::shortened(name + ": " + detail::printable(f.status.message)));
  } catch (const std::bad_alloc&) {
    scene = Scene{};
    return Status::failure(Result::too_large, name + ": out of memory");
  } catch (const std::exception& e) {
    scene = Scene{};
    return Status::failure(Result::invalid_data,
                           detail::shortened(name + ": " + detail::printable(one_line(e.what()))));
  }
  return {};
}
}  // namespace

Status load_gltf(const std::string& path, Scene& scene, const LoadOptions& options) {
  return load_gltf_with(path, scene, options, [&](tinygltf::Model& m) { load_model(path, m); });
}

Status load_gltf_memory(std::span<const uint8_t> bytes, const std::string& name, const std::string& base_dir,
                        Scene& scene, const LoadOptions& options) {
  return load_gltf_with(name, scene, options,
                        [&](tinygltf::Model& m) { load_model_memory(bytes, base_dir, m); });
}

namespace {
// Nodes and the hierarchy: one parent each, no cycles.
void convert_nodes(const tinygltf::Model& m, Scene& scene) {
  scene.nodes.resize(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Node& src = m.nodes[i];
    Node& n = scene.nodes[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    n.name = src.name;
    n.mesh = src.mesh;
    n.skin = src.skin;
    if (n.mesh >= int(m.meshes.size())) fail(where + ".mesh: " + std::to_string(n.mesh) + " out of range");
    if (n.skin >= int(m.skins.size())) fail(where + ".skin: " + std::to_string(n.skin) + " out of range");
    if (src.matrix.size() == 16) {
      n.has_matrix = true;
      for (int k = 0; k < 16; ++k) n.matrix[size_t(k)] = float(src.matrix[size_t(k)]);
    }
    if (src.translation.size() == 3)
      for (int k = 0; k < 3; ++k) n.translation[k] = float(src.translation[size_t(k)]);
    if (src.rotation.size() == 4)
      for (int k = 0; k < 4; ++k) n.rotation[k] = float(src.rotation[size_t(k)]);
    if (src.scale.size() == 3)
      for (int k = 0; k < 3; ++k) n.scale[k] = float(src.scale[size_t(k)]);
    for (double w : src.weights) n.weights.push_back(float(w));
    for (float v : n.matrix)
      if (!std::isfinite(v)) fail(where + ".matrix: holds NaN or Inf");
    for (float v : {n.translation[0], n.translation[1], n.translation[2], n.rotation[0], n.rotation[1],
                    n.rotation[2], n.rotation[3], n.scale[0], n.scale[1], n.scale[2]})
      if (!std::isfinite(v)) fail(where + ": TRS holds NaN or Inf");
    for (int c : src.children) {
      if (c < 0 || size_t(c) >= m.nodes.size())
        fail(where + ".children: node " + std::to_string(c) + " out of range");
      n.children.push_back(c);
    }
  }
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    for (int c : scene.nodes[i].children) {
      if (scene.nodes[size_t(c)].parent >= 0 || size_t(c) == i)
        fail("nodes[" + std::to_string(c) + "]: has more than one parent or is its own child (node cycle)");
      scene.nodes[size_t(c)].parent = int(i);
    }
  // A cycle: following parents comes back to a node of the same walk. Each node is walked once (its
  // state: 0 not yet, 1 on the current walk, 2 known to reach a root), so a chain of any length is
  // linear time.
  std::vector<unsigned char> state(scene.nodes.size(), 0);
  std::vector<size_t> walk;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    walk.clear();
    for (int p = int(i); p >= 0 && state[size_t(p)] != 2; p = scene.nodes[size_t(p)].parent) {
      if (state[size_t(p)] == 1) fail("nodes[" + std::to_string(p) + "]: node cycle");
      state[size_t(p)] = 1;
      walk.push_back(size_t(p));
    }
    for (size_t n : walk) state[n] = 2;
  }
}

// The default scene's root nodes (every parentless node when there is no scene).
void convert_roots(const tinygltf::Model& m, Scene& scene) {
  int scene_index = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
  if (scene_index >= int(m.scenes.size())) {
    scene.warnings.push_back("scene " + std::to_string(scene_index) + " does not exist");
    scene_index = -1;
  }
  if (scene_index >= 0) {
    for (int r : m.scenes[size_t(scene_index)].nodes) {
      if (r < 0 || size_t(r) >= scene.nodes.size())
        fail("scenes[" + std::to_string(scene_index) + "].nodes: node " + std::to_string(r) +
             " out of range");
      scene.roots.push_back(r);
    }
  } else {
    for (size_t i = 0; i < scene.nodes.size(); ++i)
      if (scene.nodes[i].parent < 0) scene.roots.push_back(int(i));
    scene.warnings.push_back("no scene: every node without a parent is a root");
  }
}

// The mesh's anchor (gltf.h): its rest bounding-box centre and the joint slot with the largest summed
// skin weight (the lowest slot on a tie).
void set_anchor(Mesh& mesh) {
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  std::vector<double> weight;
  for (const Primitive& p : mesh.primitives) {
    for (size_t i = 0; i < p.positions.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], p.positions[i]);
      hi[i % 3] = std::max(hi[i % 3], p.positions[i]);
    }
    for (size_t k = 0; k < p.joints.size(); ++k) {
      if (p.joints[k] >= weight.size()) weight.resize(size_t(p.joints[k]) + 1, 0.0);
      weight[p.joints[k]] += p.weights[k];
    }
  }
  for (int k = 0; k < 3; ++k)
    mesh.anchor[k] = lo[k] <= hi[k] ? float(0.5 * (double(lo[k]) + double(hi[k]))) : 0.0f;
  for (size_t j = 0; j < weight.size(); ++j)
    if (weight[j] > 0 && (mesh.anchor_joint < 0 || weight[j] > weight[size_t(mesh.anchor_joint)]))
      mesh.anchor_joint = int(j);
}

// The primitive's vertices in the order a spatial sort of its faces first uses them (LoadOptions),
// when `order` asks for it:
// meshoptimizer's spatial sort of the triangles (on a copy: the faces keep the file's order), then its
// vertex-fetch remap of that order; vertices no face uses follow, in the file's order. Every
// per-vertex array moves with its vertex and the indices are renamed; file_vertex records the way
// back (left empty when the order does not change).
void reorder_vertices(Primitive& p, VertexOrder order) {
  if (order == VertexOrder::file) return;
  const size_t V = p.vertex_count;
  if (V < 2 || p.indices.empty() || p.positions.size() != 3 * V) return;
  // Left as it is when its faces fetch their positions from memory well already: meshoptimizer's
  // simulation of a vertex fetch cache reads each position's bytes about once for an exporter's or an
  // optimiser's order (1.00 - 1.11 on every file of assets/), 35 times for a shuffled one.
  if (order == VertexOrder::when_scattered &&
      meshopt_analyzeVertexFetch(p.indices.data(), p.indices.size(), V, 3 * sizeof(float)).overfetch <=
          kScatteredOverfetch)
    return;
  std::vector<uint32_t> sorted(p.indices.size()), remap(V);
  meshopt_spatialSortTriangles(sorted.data(), p.indices.data(), p.indices.size(), p.positions.data(), V,
                               3 * sizeof(float));
  size_t next = meshopt_optimizeVertexFetchRemap(remap.data(), sorted.data(), sorted.size(), V);
  for (uint32_t& r : remap)
    if (r == ~0u) r = uint32_t(next++);  // unused by every face
  bool identity = true;
  for (size_t v = 0; v < V && identity; ++v) identity = remap[v] == v;
  if (identity) return;
  auto move = [&](auto& values, size_t per_vertex) {
    if (per_vertex == 0 || values.size() != per_vertex * V) return;
    std::remove_reference_t<decltype(values)> moved(values.size());
    for (size_t v = 0; v < V; ++v)
      std::copy_n(values.begin() + std::ptrdiff_t(per_vertex * v), per_vertex,
                  moved.begin() + std::ptrdiff_t(per_vertex * remap[v]));
    values.swap(moved);
  };
  move(p.positions, 3);
  move(p.normals, 3);
  move(p.tangents, 4);
  move(p.uv0, 2);
  move(p.uv1, 2);
  move(p.color0, 4);
  move(p.wrinkle_bias, 1);
  move(p.joints, p.influences);
  move(p.weights, p.influences);
  for (std::vector<float>& target : p.morph_positions) move(target, 3);
  for (uint32_t& i : p.indices) i = remap[i];
  p.file_vertex.resize(V);
  for (size_t v = 0; v < V; ++v) p.file_vertex[remap[v]] = uint32_t(v);
}

void convert_meshes(const tinygltf::Model& m, Scene& scene, const LoadOptions& options) {
  for (size_t i = 0; i < m.meshes.size(); ++i) {
    Mesh mesh;
    mesh.name = m.meshes[i].name;
    for (double w : m.meshes[i].weights) mesh.default_weights.push_back(float(w));
    const tinygltf::Value& names = m.meshes[i].extras.Get("targetNames");  // Blender and others write these
    if (names.IsArray())
      for (size_t k = 0; k < names.ArrayLen(); ++k)
        mesh.target_names.push_back(names.Get(int(k)).IsString() ? names.Get(int(k)).Get<std::string>()
                                                                 : std::string());
    for (size_t p = 0; p < m.meshes[i].primitives.size(); ++p) {
      const tinygltf::Primitive& src = m.meshes[i].primitives[p];
      const std::string where = "meshes[" + std::to_string(i) + "].primitives[" + std::to_string(p) + "]";
      if (src.mode != TINYGLTF_MODE_TRIANGLES && src.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          src.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        scene.warnings.push_back(where + ": mode " + std::to_string(src.mode) + " (points or lines) skipped");
        ++mesh.skipped_primitives;
        Primitive skipped;
        skipped.mode = src.mode;
        mesh.primitives.push_back(std::move(skipped));  // kept so primitive numbers match the file
        continue;
      }
      Primitive prim;
      convert_primitive(m, src, where, prim, scene.warnings);
      reorder_vertices(prim, options.vertex_order);
      mesh.primitives.push_back(std::move(prim));
    }
    size_t targets = 0;
    for (const Primitive& p : mesh.primitives) targets = std::max(targets, p.morph_positions.size());
    mesh.default_weights.resize(targets, 0.0f);
    set_anchor(mesh);
    scene.meshes.push_back(std::move(mesh));
  }
}

void convert_skins(const tinygltf::Model& m, Scene& scene) {
  for (size_t i = 0; i < m.skins.size(); ++i) {
    const tinygltf::Skin& src = m.skins[i];
    const std::string where = "skins[" + std::to_string(i) + "]";
    Skin skin;
    skin.name = src.name;
    skin.skeleton = src.skeleton;
    if (skin.skeleton >= int(m.nodes.size()))
      fail(where + ".skeleton: node " + std::to_string(skin.skeleton) + " out of range");
    for (int j : src.joints) {
      if (j < 0 || size_t(j) >= m.nodes.size())
        fail(where + ".joints: node " + std::to_string(j) + " out of range");
      skin.joints.push_back(j);
    }
    skin.inverse_bind.assign(skin.joints.size(), identity4());
    if (src.inverseBindMatrices >= 0) {
      const std::vector<double> ibm =
          read_accessor(m, src.inverseBindMatrices, 16, where + ".inverseBindMatrices");
      if (ibm.size() < 16 * skin.joints.size())
        fail(where + ".inverseBindMatrices: fewer matrices than joints");
      for (size_t j = 0; j < skin.joints.size(); ++j)
        for (size_t k = 0; k < 16; ++k) skin.inverse_bind[j][k] = float(ibm[16 * j + k]);
    }
    scene.skins.push_back(std::move(skin));
  }
}

// Every joint index of a skinned mesh's vertices names a joint of the skin that instances it.
void check_skinned_joints(Scene& scene) {
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& n = scene.nodes[i];
    if (n.mesh < 0) continue;
    const Mesh& mesh = scene.meshes[size_t(n.mesh)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& prim = mesh.primitives[p];
      if (!prim.influences) continue;
      if (n.skin < 0) {
        scene.warnings.push_back("nodes[" + std::to_string(i) + "]: mesh " + std::to_string(n.mesh) +
                                 " has joints but the node has no skin; not skinned");
        break;
      }
      const size_t joints = scene.skins[size_t(n.skin)].joints.size();
      for (size_t k = 0; k < prim.joints.size(); ++k)
        if (prim.weights[k] > 0 && prim.joints[k] >= joints)
          fail("meshes[" + std::to_string(n.mesh) + "].primitives[" + std::to_string(p) + "]: joint " +
               std::to_string(prim.joints[k]) + " out of range for skins[" + std::to_string(n.skin) + "] (" +
               std::to_string(joints) + " joints)");
    }
  }
}

void convert_animations(const tinygltf::Model& m, Scene& scene) {
  for (size_t i = 0; i < m.animations.size(); ++i) {
    const tinygltf::Animation& src = m.animations[i];
    const std::string where = "animations[" + std::to_string(i) + "]";
    Animation anim;
    anim.name = src.name;
    for (size_t s = 0; s < src.samplers.size(); ++s) {
      const std::string sw = where + ".samplers[" + std::to_string(s) + "]";
      AnimationSampler sampler;
      sampler.input = to_floats(read_accessor(m, src.samplers[s].input, 1, sw + ".input"));
      for (size_t k = 1; k < sampler.input.size(); ++k)
        if (sampler.input[k] < sampler.input[k - 1]) fail(sw + ".input: key times decrease");
      const std::string& interp = src.samplers[s].interpolation;
      if (interp == "STEP")
        sampler.interpolation = AnimationInterpolation::step;
      else if (interp == "CUBICSPLINE")
        sampler.interpolation = AnimationInterpolation::cubic_spline;
      else if (interp == "LINEAR" || interp.empty())
        sampler.interpolation = AnimationInterpolation::linear;
      else
        fail(sw + ".interpolation: \"" + interp + "\" is not one of LINEAR, STEP, CUBICSPLINE");
      const int out = src.samplers[s].output;
      const int comps =
          out >= 0 && size_t(out) < m.accessors.size() ? components_of(m.accessors[size_t(out)].type) : 1;
      if (comps < 1 || comps > 4) fail(sw + ".output: unsupported type");
      sampler.output = to_floats(read_accessor(m, out, comps, sw + ".output"));
      if (!sampler.input.empty()) anim.duration = std::max(anim.duration, sampler.input.back());
      anim.samplers.push_back(std::move(sampler));
    }
    for (size_t c = 0; c < src.channels.size(); ++c) {
      const std::string cw = where + ".channels[" + std::to_string(c) + "]";
      AnimationChannel ch;
      ch.sampler = src.channels[c].sampler;
      ch.node = src.channels[c].target_node;
      bool known = false;
      ch.path = parse_path(src.channels[c].target_path, known);
      if (!known) {
        scene.warnings.push_back(cw + ".target.path: \"" + src.channels[c].target_path +
                                 "\" not supported; channel skipped");
        continue;
      }
      if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
        fail(cw + ".sampler: " + std::to_string(ch.sampler) + " out of range");
      if (ch.node < 0) continue;  // no target: nothing to animate
      if (size_t(ch.node) >= scene.nodes.size())
        fail(cw + ".target.node: " + std::to_string(ch.node) + " out of range");
      const AnimationSampler& sampler = anim.samplers[size_t(ch.sampler)];
      size_t width = ch.path == AnimationPath::rotation ? 4 : 3;
      if (ch.path == AnimationPath::weights) {
        const Node& n = scene.nodes[size_t(ch.node)];
        width = n.mesh >= 0 ? scene.meshes[size_t(n.mesh)].default_weights.size() : 0;
        if (width == 0) {
          // Blender 3.4 writes these when shape keys are animated but not exported: nothing to animate.
          scene.warnings.push_back(
              cw + ": animates morph weights of a node without morph targets; channel skipped");
          continue;
        }
      }
      const size_t per_key = width * (sampler.interpolation == AnimationInterpolation::cubic_spline ? 3 : 1);
      if (sampler.output.size() != per_key * sampler.input.size())
        fail(cw + ": the sampler has " + std::to_string(sampler.output.size()) + " output values, expected " +
             std::to_string(per_key * sampler.input.size()));
      anim.channels.push_back(ch);
    }
    scene.animations.push_back(std::move(anim));
  }
}

// A texture reference's KHR_texture_transform as a 2 x 3 matrix (uv' = M * (u, v, 1)): M = T(offset)
// * R(rotation) * S(scale), as the extension defines it; its texCoord replaces the reference's own.
void read_texture_transform(const tinygltf::ExtensionMap& extensions, const std::string& where,
                            float (&uv)[2][3], int& texcoord) {
  const auto t = extensions.find("KHR_texture_transform");
  if (t == extensions.end()) return;
  const tinygltf::Value& e = t->second;
  auto number = [](const tinygltf::Value& v, double fallback) {
    return v.IsNumber() || v.IsInt() || v.IsReal() ? v.GetNumberAsDouble() : fallback;
  };
  const tinygltf::Value &offset = e.Get("offset"), &scale = e.Get("scale");
  const double ox = offset.IsArray() && offset.ArrayLen() == 2 ? number(offset.Get(0), 0) : 0;
  const double oy = offset.IsArray() && offset.ArrayLen() == 2 ? number(offset.Get(1), 0) : 0;
  const double sx = scale.IsArray() && scale.ArrayLen() == 2 ? number(scale.Get(0), 1) : 1;
  const double sy = scale.IsArray() && scale.ArrayLen() == 2 ? number(scale.Get(1), 1) : 1;
  const double r = number(e.Get("rotation"), 0);
  if (e.Has("texCoord")) {
    const double n = number(e.Get("texCoord"), 0);
    if (!(n >= 0 && n <= 1e6) || n != std::floor(n))
      fail(where + ".extensions.KHR_texture_transform.texCoord: not a texture coordinate set number");
    texcoord = int(n);
  }
  const double values[6] = {std::cos(r) * sx, std::sin(r) * sy, ox, -std::sin(r) * sx, std::cos(r) * sy, oy};
  for (double v : values)
    if (!std::isfinite(v)) fail(where + ".extensions.KHR_texture_transform: holds NaN or Inf");
  for (int k = 0; k < 6; ++k) uv[k / 3][k % 3] = float(values[k]);
}

// Materials and the textures' images.
void convert_materials(const tinygltf::Model& m, Scene& scene) {
  for (const tinygltf::Texture& t : m.textures)
    scene.texture_images.push_back(t.source >= 0 && size_t(t.source) < m.images.size() ? t.source : -1);
  for (size_t i = 0; i < m.materials.size(); ++i) {
    Material mat;
    mat.name = m.materials[i].name;
    mat.normal_texture = m.materials[i].normalTexture.index;
    mat.normal_scale = float(m.materials[i].normalTexture.scale);
    mat.normal_texcoord = m.materials[i].normalTexture.texCoord;
    const tinygltf::PbrMetallicRoughness& pbr = m.materials[i].pbrMetallicRoughness;
    for (size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k) {
      mat.base_color[k] = float(pbr.baseColorFactor[k]);
      if (!std::isfinite(mat.base_color[k]))
        fail("materials[" + std::to_string(i) + "].pbrMetallicRoughness.baseColorFactor: holds NaN or Inf");
    }
    mat.base_color_texture = pbr.baseColorTexture.index;
    if (pbr.baseColorTexture.index >= 0 && size_t(pbr.baseColorTexture.index) < scene.texture_images.size())
      mat.base_color_image = scene.texture_images[size_t(pbr.baseColorTexture.index)];
    const std::string where = "materials[" + std::to_string(i) + "]";
    read_texture_transform(m.materials[i].normalTexture.extensions, where + ".normalTexture", mat.normal_uv,
                           mat.normal_texcoord);
    mat.base_color_texcoord = pbr.baseColorTexture.texCoord;
    read_texture_transform(pbr.baseColorTexture.extensions, where + ".pbrMetallicRoughness.baseColorTexture",
                           mat.base_color_uv, mat.base_color_texcoord);
    const tinygltf::OcclusionTextureInfo& occlusion = m.materials[i].occlusionTexture;
    mat.occlusion_texture = occlusion.index;
    if (occlusion.index >= 0 && size_t(occlusion.index) < scene.texture_images.size())
      mat.occlusion_image = scene.texture_images[size_t(occlusion.index)];
    mat.occlusion_texcoord = occlusion.texCoord;
    if (!std::isfinite(occlusion.strength)) fail(where + ".occlusionTexture.strength: holds NaN or Inf");
    mat.occlusion_strength = float(std::clamp(occlusion.strength, 0.0, 1.0));
    if (mat.occlusion_strength != occlusion.strength)
      scene.warnings.push_back(where + ".occlusionTexture.strength: " + std::to_string(occlusion.strength) +
                               " is outside [0, 1]; " + std::to_string(mat.occlusion_strength) + " is used");
    read_texture_transform(occlusion.extensions, where + ".occlusionTexture", mat.occlusion_uv,
                           mat.occlusion_texcoord);
    for (int* texcoord : {&mat.normal_texcoord, &mat.base_color_texcoord, &mat.occlusion_texcoord})
      if (*texcoord < 0 || *texcoord > 1) {
        scene.warnings.push_back(where + ": a texture reads TEXCOORD_" + std::to_string(*texcoord) +
                                 "; wrinkles reads TEXCOORD_0 and TEXCOORD_1, so TEXCOORD_0 is used");
        *texcoord = 0;
      }
    if (mat.normal_texture >= 0 && size_t(mat.normal_texture) < scene.texture_images.size())
      mat.normal_image = scene.texture_images[size_t(mat.normal_texture)];
    else if (mat.normal_texture >= 0)
      scene.warnings.push_back("materials[" + std::to_string(i) + "].normalTexture: texture " +
                               std::to_string(mat.normal_texture) + " out of range");
    scene.materials.push_back(mat);
  }
}

// Images, kept as their encoded bytes (decoding is io/image.h's business).
void convert_images(const tinygltf::Model& m, Scene& scene) {
  for (const tinygltf::Image& src : m.images) {
    ImageRef img;
    img.name = src.name;
    // tinygltf drops a data URI once decoded: no uri and no buffer view means it was one.
    const bool data_uri = src.uri.rfind("data:", 0) == 0 || (src.uri.empty() && src.bufferView < 0);
    img.uri = data_uri ? "(data URI)" : src.uri;
    img.mime_type = src.mimeType;
    img.buffer_view = src.bufferView;
    img.embedded = src.bufferView >= 0 || data_uri;
    img.bytes = src.image;
    if (src.bufferView >= 0) {
      const size_t length = size_t(src.bufferView) < m.bufferViews.size()
                                ? m.bufferViews[size_t(src.bufferView)].byteLength
                                : 0;
      const View v = checked_view(m, src.bufferView, 0, length ? 1 : 0, length,
                                  "images[" + std::to_string(scene.images.size()) + "]");
      img.bytes.assign(v.base, v.base + length);
    }
    if (img.bytes.empty())
      scene.warnings.push_back("image \"" + (src.name.empty() ? src.uri : src.name) + "\" could not be read");
    scene.images.push_back(std::move(img));
  }
}

void convert(const tinygltf::Model& m, Scene& scene, const LoadOptions& options) {
  scene.extensions_used = m.extensionsUsed;
  scene.extensions_required = m.extensionsRequired;
  convert_nodes(m, scene);
  convert_roots(m, scene);
  convert_meshes(m, scene, options);
  convert_skins(m, scene);
  check_skinned_joints(scene);
  convert_animations(m, scene);
  convert_materials(m, scene);
  convert_images(m, scene);
}
}  // namespace

}  // namespace wr::io
