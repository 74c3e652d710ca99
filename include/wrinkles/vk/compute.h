// The dynamic-wrinkle compute pipeline on Vulkan: the shipped compute shaders (as SPIR-V) run on a
// Vulkan 1.1 device that the library creates or adopts from the host, over the GPU data contract
// (wrinkles/gpu_data.h, docs/gpu-contract.md). Each frame either deforms the mesh on the GPU
// (upload_deformation once, then update with a Pose: morph targets and skinning in deform.comp) or
// takes the deformed positions from the host (update with positions: it deformed them itself, on the
// CPU or in its own pass); then the library runs the face pass, the gather and the beyond-the-talk
// passes, and the weights are in a buffer the host may read back or bind in its own shaders.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/status.h"
#include "wrinkles/strain.h"
#include "wrinkles/topology.h"

namespace wr::vk {

struct ContextOptions {
  // Enables the Khronos validation layer (VK_LAYER_KHRONOS_validation) and counts its warnings and
  // errors (Context::validation_messages); creation fails if the layer is not installed.
  bool validation = false;
};

// A host's own Vulkan objects, adopted as they are: the library creates its buffers, pipelines and
// command pool on `device` and submits to `queue` (of a family with compute), and destroys nothing
// of the host's. The device must be Vulkan 1.1 or later.
struct HostDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  // Whether the host enabled the shaderFloat64 feature on `device`: the GPU deformation then runs in
  // double (the CPU's bits), else in float.
  bool shader_float64 = false;
};

class Context {
 public:
  // A new instance and device (the first physical device with a compute queue), or nullptr and the
  // reason in `error`.
  static std::unique_ptr<Context> create(Status& error, const ContextOptions& options = {});
  static std::unique_ptr<Context> adopt(const HostDevice& host, Status& error);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const std::string& device_name() const { return device_name_; }
  // The validation layer's warnings and errors so far (0 without validation), and the first's text.
  size_t validation_messages() const { return messages_; }
  const std::string& first_validation_message() const { return first_message_; }

  VkInstance instance() const { return instance_; }
  VkDevice device() const { return device_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  // shaderFloat64 is enabled on the device (create enables it where the device has it).
  bool shader_float64() const { return float64_; }

 private:
  Context() = default;
  friend struct ContextAccess;
  bool owned_ = false;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  bool float64_ = false;
  std::string device_name_;
  size_t messages_ = 0;
  std::string first_message_;
};

// The SPIR-V of the pipeline's compute shaders, by file name ("face_weights.comp", ...).
struct Shaders {
  std::vector<std::string> names;
  std::vector<std::vector<uint32_t>> code;
  // The library's own: compiled from its GLSL when the library was built.
  static Shaders built_in();
  // NAME.spv for each shader of built_in() from `folder` (e.g. built from the shipped HLSL); a
  // missing or malformed file is an error naming it.
  static Status load(const std::string& folder, Shaders& out);
  const std::vector<uint32_t>* find(const std::string& name) const;
};

// One frame's settings.
struct WeightSettings {
  float gain_stretch = 1.0f, gain_compress = 1.0f;
  StrainOptions strain;  // plain(): the talk's frame
  float dt = 0.0f;       // seconds since the previous frame (temporal smoothing)
  // Precision::compact (weights.h): the CPU's compact bits; the talk's frame only (update refuses it
  // with options beyond the talk).
  Precision precision = Precision::exact;
};

// The mesh's own vertex data for deforming it on the GPU, in the topology's vertex order.
struct DeformSource {
  std::span<const float> rest;           // 3 floats a vertex: the positions the topology was built from
  std::span<const float> normals;        // 3 a vertex, or empty; deformed for the host's shading
  std::span<const float> tangents;       // 4 a vertex (w: handedness), or empty
  std::span<const uint32_t> joints;      // 8 a vertex (unused slots 0), or empty: nothing skinned
  std::span<const float> joint_weights;  // 8 a vertex, with joints
  std::span<const uint32_t> influences;  // a vertex: 0 (not skinned), 4 or 8; with joints
  uint32_t morph_count = 0;
  std::span<const float> morph_deltas;  // morph_count x vertices x 3, target-major
};

// best: double where the context has shaderFloat64 (the CPU's bits), else float; float32: float
// always (within float roundings of the CPU; what a host without 64-bit floats gets).
enum class DeformPrecision { best, float32 };

// One frame's pose for the GPU deformation: morph targets, then linear blend skinning of positions
// relative to rest_origin, then the skeleton root's scale (the operations of io::deform_instance).
struct Pose {
  bool skinned = false;
  std::span<const float> joint_matrices;  // 16 floats a joint, column-major
  float inv_scale = 1.0f;                 // 1 / the skeleton root's scale against its bind pose
  float rest_origin[3] = {0, 0, 0};       // subtracted from the rest positions first (the mesh's anchor)
  std::span<const float> morph_weights;   // one a morph target (missing ones count 0)
};

// One mesh's buffers and the pipeline over them.
class ComputeMesh {
 public:
  explicit ComputeMesh(Context& context);
  ~ComputeMesh();
  ComputeMesh(const ComputeMesh&) = delete;
  ComputeMesh& operator=(const ComputeMesh&) = delete;

  // Uploads the topology's GPU data and the rest-pose bias (a float per vertex, or empty for none);
  // `strain` (built from the same topology) for the edge or directional measure, else nullptr;
  // `shaders` nullptr for the built-in ones.
  Status upload(const Topology& topology, std::span<const float> bias, const StrainTopology* strain = nullptr,
                const Shaders* shaders = nullptr);
  // One frame: the deformed positions (3 floats a vertex, `stride` bytes apart, 0 = packed) are
  // uploaded and every pass runs; returns when the GPU is done.
  Status update(const float* deformed, size_t stride, const WeightSettings& settings);
  // The mesh's vertex data for update(Pose): after upload, once (again after each upload). Returns
  // ok, or invalid_argument naming the array of the wrong size, or unsupported without the shader.
  Status upload_deformation(const DeformSource& source, DeformPrecision precision = DeformPrecision::best);
  // One frame deformed on the GPU (deform.comp over the vertices first), then every pass as update
  // above; returns when the GPU is done.
  Status update(const Pose& pose, const WeightSettings& settings);
  // Whether update(Pose) deforms in double (false before upload_deformation).
  bool deforms_in_double() const { return double_deform_; }
  // The deformed vertices of the last update (std430 records of position, normal, tangent: vec4 each),
  // for the host's shading; valid as weights_buffer() is.
  VkBuffer deformed_buffer() const;

  // The weights of the last update: a float per vertex, or (s_u, s_v) per vertex for the
  // directional measure.
  Status read_weights(std::vector<float>& out) const;
  // The next update with temporal smoothing takes its input as it is.
  void reset_temporal() { temporal_started_ = false; }

  // The buffer of the finished weights (a float per vertex, std430; s_u for the directional measure),
  // for the host's own shaders; valid until the next upload or the ComputeMesh's end. The update's
  // writes are complete when update returns.
  VkBuffer weights_buffer() const;
  size_t vertex_count() const { return vertex_count_; }

  struct Impl;

 private:
  Context* context_;
  std::unique_ptr<Impl> impl_;
  size_t vertex_count_ = 0, face_count_ = 0;
  Measure measure_ = Measure::area;
  Smoothing smoothing_ = Smoothing::angle;
  uint32_t channels_ = 1;
  bool temporal_started_ = false;
  bool double_deform_ = false;
  Status run(const WeightSettings& settings, bool deform);
};

}  // namespace wr::vk
