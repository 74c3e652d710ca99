// KHR_draco_mesh_compression (docs/conventions.md): each compressed primitive is decoded with Debian's
// draco library and its attributes and indices written into a new buffer of the model, with buffer
// views for the accessors that the primitive names, so the rest of the importer reads them like any
// other file. Per the extension, the decoded point order is the accessors' order.
#include <draco/compression/decode.h>

#include <cmath>
#include <cstring>

#include "gltf_extensions.h"

namespace wr::io::detail {

namespace {

// Writes one value of `type` (a glTF component type) at p; normalized integers take v in [0, 1] or
// [-1, 1], others v as an integer.
void store(uint8_t* p, int type, bool normalized, double v) {
  auto integer = [&](double max, double min) {
    return std::clamp(std::round(normalized ? v * max : v), min, max);
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      const float f = float(v);
      std::memcpy(p, &f, 4);
      return;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      *p = uint8_t(integer(255, 0));
      return;
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      *p = uint8_t(int8_t(integer(127, -128)));
      return;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      const uint16_t x = uint16_t(integer(65535, 0));
      std::memcpy(p, &x, 2);
      return;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      const int16_t x = int16_t(integer(32767, -32768));
      std::memcpy(p, &x, 2);
      return;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      const uint32_t x = uint32_t(std::clamp(std::round(v), 0.0, 4294967295.0));
      std::memcpy(p, &x, 4);
      return;
    }
  }
}

double max_of(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 255;
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return 127;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 65535;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return 32767;
  }
  return 1;
}

// The Draco bitstream's own counts, read before decoding (the spec's ParseHeader, metadata and
// connectivity headers), so a stream that claims far more faces than its bytes can hold is refused
// before the decoder loops over them. Returns "" with `faces` set, or the cause.
struct StreamReader {
  const uint8_t* p;
  size_t left;
  bool u8(uint32_t& v) {
    if (!left) return false;
    v = *p++;
    --left;
    return true;
  }
  bool var(uint64_t& v) {  // varUI32: little-endian base 128
    v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      uint32_t b;
      if (!u8(b)) return false;
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;
  }
  bool skip(uint64_t n) {
    if (n > left) return false;
    p += n;
    left -= size_t(n);
    return true;
  }
  bool metadata_element(int depth) {
    uint64_t entries, subs;
    if (depth > 16 || !var(entries)) return false;
    for (uint64_t e = 0; e < entries; ++e) {
      uint32_t key, value;
      if (!u8(key) || !skip(key) || !u8(value) || !skip(value)) return false;
    }
    if (!var(subs)) return false;
    for (uint64_t k = 0; k < subs; ++k) {
      uint32_t key;
      if (!u8(key) || !skip(key) || !metadata_element(depth + 1)) return false;
    }
    return true;
  }
};

Status stream_faces(const uint8_t* data, size_t size, uint64_t& faces) {
  StreamReader r{data, size};
  if (size < 11 || std::memcmp(data, "DRACO", 5) != 0)
    return Status::failure(Result::invalid_data, "not a Draco stream");
  const uint32_t major = data[5], minor = data[6], type = data[7], method = data[8];
  const uint32_t flags = uint32_t(data[9]) | uint32_t(data[10]) << 8;
  if (major != 2 || minor != 2)
    return Status::failure(Result::unsupported, "Draco bitstream " + std::to_string(major) + "." +
                                                    std::to_string(minor) + " (2.2 is read)");
  if (type != 1) return Status::failure(Result::invalid_data, "not a triangle mesh");
  r.skip(11);
  if (flags & 0x8000) {
    uint64_t attributes;
    if (!r.var(attributes)) return Status::failure(Result::data_too_short, "truncated metadata");
    for (uint64_t a = 0; a < attributes; ++a) {
      uint64_t id;
      if (!r.var(id) || !r.metadata_element(0))
        return Status::failure(Result::data_too_short, "truncated metadata");
    }
    if (!r.metadata_element(0)) return Status::failure(Result::data_too_short, "truncated metadata");
  }
  if (method == 0) {
    if (!r.var(faces)) return Status::failure(Result::data_too_short, "truncated connectivity header");
  } else if (method == 1) {
    uint32_t traversal;
    uint64_t vertices;
    if (!r.u8(traversal) || !r.var(vertices) || !r.var(faces))
      return Status::failure(Result::data_too_short, "truncated connectivity header");
  } else {
    return Status::failure(Result::invalid_data, "unknown encoder method " + std::to_string(method));
  }
  return {};
}

// Decodes one primitive; "" or the cause.
tinygltf::Accessor* accessor_of(tinygltf::Model& model, int index) {
  return index >= 0 && size_t(index) < model.accessors.size() ? &model.accessors[size_t(index)] : nullptr;
}

// The extension's compressed bytes (its bufferView, checked to lie inside its buffer).
Status compressed_bytes(const tinygltf::Model& model, const tinygltf::Value& ext,
                        std::span<const unsigned char>& bytes) {
  const tinygltf::Value& view_value = ext.Get("bufferView");
  if (!view_value.IsNumber() && !view_value.IsInt())
    return Status::failure(Result::invalid_data, "bufferView missing");
  const int view = view_value.GetNumberAsInt();
  if (view < 0 || size_t(view) >= model.bufferViews.size())
    return Status::failure(Result::invalid_data, "bufferView " + std::to_string(view) + " out of range");
  const tinygltf::BufferView& bv = model.bufferViews[size_t(view)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
    return Status::failure(Result::invalid_data, "buffer out of range");
  const std::vector<unsigned char>& src = model.buffers[size_t(bv.buffer)].data;
  if (bv.byteOffset > src.size() || bv.byteLength > src.size() - bv.byteOffset)
    return Status::failure(Result::invalid_data, "the compressed bytes lie outside their buffer");
  bytes = std::span(src).subspan(bv.byteOffset, bv.byteLength);
  return {};
}

// What the accessors promise, and the faces the stream claims, bounded by what the compressed bytes
// can justify: checked before anything is decoded.
Status check_claims(tinygltf::Model& model, const tinygltf::Primitive& prim,
                    const tinygltf::Value& attributes, std::span<const unsigned char> bytes) {
  uint64_t promised = 0;
  for (const auto& [name, accessor] : prim.attributes) {
    const tinygltf::Accessor* a = accessor_of(model, accessor);
    if (a && attributes.Has(name)) promised += uint64_t(a->count) * 16;
  }
  if (const tinygltf::Accessor* a = accessor_of(model, prim.indices)) promised += uint64_t(a->count) * 4;
  const uint64_t limit = kMeshoptExpansion * uint64_t(bytes.size()) + (uint64_t(1) << 20);
  if (promised > limit)
    return Status::failure(Result::too_large, "the accessors promise " + std::to_string(promised) +
                                                  " decoded bytes from " + std::to_string(bytes.size()) +
                                                  " compressed ones (more than " +
                                                  std::to_string(kMeshoptExpansion) + " times, the limit)");

  // Real streams spend well over a byte per face (edgebreaker connectivity plus attributes); at most
  // kDracoFacesPerByte faces per compressed byte (plus 1024) are decoded.
  uint64_t faces_claimed = 0;
  if (Status error = stream_faces(bytes.data(), bytes.size(), faces_claimed); !error)
    return Status::failure(error.code, "the compressed data is malformed (" + error.message + ")");
  if (faces_claimed > kDracoFacesPerByte * uint64_t(bytes.size()) + 1024)
    return Status::failure(Result::too_large, "the stream claims " + std::to_string(faces_claimed) +
                                                  " faces in " + std::to_string(bytes.size()) +
                                                  " bytes (more than " + std::to_string(kDracoFacesPerByte) +
                                                  " a byte, the limit)");
  return {};
}

// The decoded mesh into a new buffer, with a view for the indices and for each attribute the
// extension names; their accessors now point there.
Status store_decoded(tinygltf::Model& model, tinygltf::Primitive& prim, const tinygltf::Value& attributes,
                     const draco::Mesh& decoded, uint64_t& decoded_bytes) {
  const draco::Mesh* mesh = &decoded;
  const uint64_t points = mesh->num_points(), faces = mesh->num_faces();
  std::vector<unsigned char> out;
  auto add_view = [&](size_t bytes) {
    while (out.size() % 4) out.push_back(0);
    tinygltf::BufferView v;
    v.buffer = int(model.buffers.size());  // the buffer appended below
    v.byteOffset = out.size();
    v.byteLength = bytes;
    out.resize(out.size() + bytes, 0);
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size() - 1);
  };
  // Indices.
  if (tinygltf::Accessor* a = accessor_of(model, prim.indices)) {
    if (a->count != faces * 3)
      return Status::failure(Result::invalid_data, "indices: accessor count " + std::to_string(a->count) +
                                                       ", the decoded mesh has " + std::to_string(faces * 3));
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a->componentType));
    if (size <= 0) return Status::failure(Result::invalid_data, "indices: bad componentType");
    const int v = add_view(size_t(faces) * 3 * size_t(size));
    uint8_t* p = out.data() + model.bufferViews[size_t(v)].byteOffset;
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
      for (int k = 0; k < 3; ++k, p += size)
        store(p, a->componentType, false, double(mesh->face(f)[k].value()));
    a->bufferView = v;
    a->byteOffset = 0;
    a->sparse.isSparse = false;
  }
  // Attributes named by the extension.
  for (const auto& [name, accessor] : prim.attributes) {
    if (!attributes.Has(name)) continue;
    tinygltf::Accessor* a = accessor_of(model, accessor);
    if (!a) return Status::failure(Result::invalid_data, name + ": accessor out of range");
    const tinygltf::Value& id = attributes.Get(name);
    if (!id.IsNumber() && !id.IsInt())
      return Status::failure(Result::invalid_data, name + ": attribute id missing");
    const draco::PointAttribute* att = mesh->GetAttributeByUniqueId(uint32_t(id.GetNumberAsInt()));
    if (!att)
      return Status::failure(
          Result::invalid_data,
          name + ": no attribute " + std::to_string(id.GetNumberAsInt()) + " in the compressed data");
    if (a->count != points)
      return Status::failure(Result::invalid_data, name + ": accessor count " + std::to_string(a->count) +
                                                       ", the decoded mesh has " + std::to_string(points));
    const int comps = tinygltf::GetNumComponentsInType(uint32_t(a->type)),
              size = tinygltf::GetComponentSizeInBytes(uint32_t(a->componentType));
    if (comps <= 0 || comps > 16 || size <= 0)
      return Status::failure(Result::invalid_data, name + ": bad accessor type");
    const int v = add_view(size_t(points) * size_t(comps) * size_t(size));
    uint8_t* p = out.data() + model.bufferViews[size_t(v)].byteOffset;
    const bool rescale = a->normalized && !att->normalized() && att->data_type() != draco::DT_FLOAT32;
    const double scale = rescale ? 1.0 / max_of(a->componentType) : 1.0;
    float value[16];
    for (draco::PointIndex i(0); i < mesh->num_points(); ++i) {
      if (!att->ConvertValue<float>(att->mapped_index(i), int8_t(comps), value))
        return Status::failure(Result::invalid_data, name + ": cannot convert the decoded values");
      for (int c = 0; c < comps; ++c, p += size)
        store(p, a->componentType, a->normalized, double(value[c]) * scale);
    }
    a->bufferView = v;
    a->byteOffset = 0;
    a->sparse.isSparse = false;
  }
  decoded_bytes += out.size();
  tinygltf::Buffer decoded_buffer;
  decoded_buffer.data = std::move(out);
  model.buffers.push_back(std::move(decoded_buffer));
  return {};
}

Status decode_primitive(tinygltf::Model& model, tinygltf::Primitive& prim, const tinygltf::Value& ext,
                        uint64_t& decoded_bytes) {
  std::span<const unsigned char> bytes;
  if (Status s = compressed_bytes(model, ext, bytes); !s) return s;
  const tinygltf::Value& attributes = ext.Get("attributes");
  if (!attributes.IsObject()) return Status::failure(Result::invalid_data, "attributes missing");
  if (Status s = check_claims(model, prim, attributes, bytes); !s) return s;
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    return Status::failure(Result::invalid_data,
                           "the compressed data is malformed (" + decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  return store_decoded(model, prim, attributes, *mesh, decoded_bytes);
}

}  // namespace

Status decode_draco(tinygltf::Model& model) {
  uint64_t decoded = 0;
  for (size_t m = 0; m < model.meshes.size(); ++m)
    for (size_t p = 0; p < model.meshes[m].primitives.size(); ++p) {
      tinygltf::Primitive& prim = model.meshes[m].primitives[p];
      const auto ext = prim.extensions.find("KHR_draco_mesh_compression");
      if (ext == prim.extensions.end()) continue;
      const tinygltf::Value value = ext->second;  // a copy: decoding appends to the model
      if (Status error = decode_primitive(model, prim, value, decoded); !error)
        return std::move(error).within("meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) +
                                       "]: KHR_draco_mesh_compression");
      if (decoded > kMaxDecodedBytes)
        return Status::failure(Result::too_large, "KHR_draco_mesh_compression: more than " +
                                                      std::to_string(kMaxDecodedBytes) + " decoded bytes");
    }
  return {};
}

}  // namespace wr::io::detail
