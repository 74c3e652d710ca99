// The dynamic-wrinkle compute pipeline on Vulkan: the shipped compute shaders (as SPIR-V) run on a
// Vulkan 1.1 device that the library creates or adopts from the host, over the GPU data contract
// (wrinkles/gpu_data.h, docs/gpu-contract.md). The host uploads the deformed positions of each frame
// (it deforms its vertices itself, on the CPU or in its own pass); the library runs the face pass,
// the gather and the beyond-the-talk passes, and the weights are in a buffer the host may read back
// or bind in its own shaders.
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
};

}  // namespace wr::vk
