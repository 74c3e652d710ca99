// glTF extensions and loading limits (docs/conventions.md), around tinygltf (which knows none of them):
//   - before parsing: the required extensions are checked (one we do not support is refused, named),
//     a .glb's chunks are checked against its header (a truncated file says how many bytes are missing),
//     and EXT_meshopt_compression's fallback buffers, which hold no bytes, are replaced by a one-byte
//     placeholder so tinygltf accepts them;
//   - after parsing: each EXT_meshopt_compression buffer view is decoded into its fallback buffer with
//     meshoptimizer's decoders and filters, the decoded size bounded by what the compressed bytes can
//     justify (kMeshoptExpansion).
// KHR_draco_mesh_compression is decoded per primitive (decode_draco, gltf_draco.cpp), bounded the same way; KHR_mesh_quantization needs no
// decoding (normalized integer accessors are read as such); KHR_texture_transform is read with the
// material.
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/status.h"

namespace wr::io::detail {

// The extensions a file may require. Any other name in extensionsRequired refuses the file.
inline constexpr const char* kSupportedRequired[] = {"KHR_mesh_quantization", "EXT_meshopt_compression",
                                                     "KHR_draco_mesh_compression", "KHR_texture_transform"};

// A meshopt fallback buffer may be at most this many times the size of the file's other buffers
// (plus 1 MiB), and never above kMaxDecodedBytes: real files compress 2-8 times. The same bound holds
// for what a Draco primitive's accessors promise against its compressed bytes.
inline constexpr uint64_t kMeshoptExpansion = 64;
inline constexpr uint64_t kMaxDecodedBytes = uint64_t(1) << 30;
// A Draco stream may claim at most this many faces per compressed byte (plus 1024): draco_transcoder's
// sleeve spends 12 bytes a face, the densest edgebreaker streams about one.
inline constexpr uint64_t kDracoFacesPerByte = 8;

struct Prepared {
  std::vector<uint8_t> bytes;            // what tinygltf parses (the input, or a rewritten copy)
  std::vector<int> fallback_buffers;     // meshopt fallback buffers that were replaced
  std::vector<uint64_t> fallback_sizes;  // their byteLength as the file gives it
  // Each external buffer's URI (percent escapes decoded) and byteLength: a file longer than its
  // byteLength is read up to it (glTF allows the longer file).
  std::vector<std::pair<std::string, uint64_t>> buffer_lengths;
  bool rewritten = false;
  std::span<const uint8_t> json;  // the input's JSON (its chunk in a .glb); valid while the input is
};

// Checks and rewrites `input` (.glb by its magic, else .gltf JSON). Returns ok or the code and the cause.
Status prepare(std::span<const uint8_t> input, Prepared& out);

// Where and why a file that tinygltf refused (with `tinygltf_error`, which names no glTF path) breaks
// glTF's rules: "accessors[2].type: missing (a required string)". Checks each object's required
// properties and the types of the properties wrinkles reads, in the order of the file. Returns "" when
// it finds nothing (the caller then passes tinygltf's own words on).
std::string explain_refusal(std::span<const uint8_t> json, const std::string& tinygltf_error);

// Decodes the meshopt buffer views of `model` into the fallback buffers. Returns ok or the code and the cause
// ("bufferViews[3]: EXT_meshopt_compression: ...").
Status decode_meshopt(tinygltf::Model& model, const Prepared& prepared);

// Decodes every KHR_draco_mesh_compression primitive into a new buffer with views for its accessors
// (src/io/gltf_draco.cpp). Returns ok or the code and the cause ("meshes[0].primitives[1]: ...").
Status decode_draco(tinygltf::Model& model);

}  // namespace wr::io::detail
