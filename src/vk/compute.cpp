#include "wrinkles/vk/compute.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>

#include "wrinkles/gl/gpu_types.h"  // VertexIn, DeformedVertex, MeshParams: the std430 / std140 records
#include "../embedded_files.h"
#include "wrinkles/gpu_data.h"

namespace wr::vk {

// The shaders compiled at build time (generated/vk_spirv.cpp).
namespace built {
extern const detail::EmbeddedFile kShaders[];
extern const size_t kShaders_count;
}  // namespace built

namespace {

// A Vulkan create-info struct, zeroed, of the given type.
template <class T>
T vk_struct(VkStructureType type) {
  T t{};
  t.sType = type;
  return t;
}

std::string vk_result(VkResult r) { return "VkResult " + std::to_string(int(r)); }

Status failure(const std::string& what, VkResult r) {
  return Status::failure(Result::gpu_error, "Vulkan: " + what + " failed (" + vk_result(r) + ")");
}

// The compute shaders a frame runs, in the order of the pass list below.
enum Pipeline {
  face_weights,
  gather,
  face_weights_compact,  // Precision::compact's talk's frame
  gather_compact,
  strain_edge,
  strain_faces,
  strain_gather,
  strain_finish,
  strain_directional,
  strain_directional_gather,
  pipeline_count
};
constexpr const char* kPipelineShaders[pipeline_count] = {
    "face_weights.comp",         "gather_weights.comp",
    "face_weights_compact.comp", "gather_weights_compact.comp",
    "strain_edge.comp",          "strain_faces.comp",
    "strain_gather.comp",        "strain_finish.comp",
    "strain_directional.comp",   "strain_directional_gather.comp"};

// The storage bindings of set 0 (wrinkles_gpu.h); every one gets a buffer (16 bytes where a frame
// does not use it), so each pipeline's statically used bindings are valid whatever the options.
constexpr uint32_t kStorageBindings = WR_SSBO_CORNER_WEIGHTS16 + 1;

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

}  // namespace

struct ContextAccess {
  static void message(Context& c, const char* text) {
    if (c.messages_++ == 0) c.first_message_ = text ? text : "";
  }
  static Context* make() { return new Context(); }
};

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)
    ContextAccess::message(*static_cast<Context*>(user), data ? data->pMessage : nullptr);
  return VK_FALSE;
}

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

}  // namespace

std::unique_ptr<Context> Context::create(Status& error, const ContextOptions& options) {
  std::unique_ptr<Context> c(ContextAccess::make());
  c->owned_ = true;
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  if (options.validation && !has_layer(layer)) {
    error = Status::failure(
        Result::unsupported,
        "Vulkan: the validation layer VK_LAYER_KHRONOS_validation is not installed (vulkan-validationlayers)");
    return nullptr;
  }
  VkApplicationInfo app = vk_struct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "wrinkles";
  app.apiVersion = VK_API_VERSION_1_1;
  VkDebugUtilsMessengerCreateInfoEXT messenger =
      vk_struct<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  messenger.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger.pfnUserCallback = on_message;
  messenger.pUserData = c.get();
  VkInstanceCreateInfo info = vk_struct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  info.pApplicationInfo = &app;
  if (options.validation) {
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = &layer;
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = &extension;
    info.pNext = &messenger;  // also reports on instance creation and destruction
  }
  if (VkResult r = vkCreateInstance(&info, nullptr, &c->instance_); r != VK_SUCCESS) {
    error = r == VK_ERROR_INCOMPATIBLE_DRIVER
                ? Status::failure(Result::unsupported,
                                  "Vulkan: no Vulkan 1.1 driver (install mesa-vulkan-drivers for lavapipe)")
                : failure("vkCreateInstance", r);
    return nullptr;
  }
  if (options.validation) {
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(c->instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create_messenger ||
        create_messenger(c->instance_, &messenger, nullptr, &c->messenger_) != VK_SUCCESS) {
      error = Status::failure(Result::gpu_error, "Vulkan: cannot create the validation layer's messenger");
      return nullptr;
    }
  }
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(c->instance_, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(c->instance_, &n, devices.data());
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(d, &props);
    if (props.apiVersion < VK_API_VERSION_1_1) continue;
    uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, nullptr);
    std::vector<VkQueueFamilyProperties> family(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, family.data());
    for (uint32_t q = 0; q < families; ++q)
      if (family[q].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        c->physical_ = d;
        c->queue_family_ = q;
        c->device_name_ = props.deviceName;
        break;
      }
    if (c->physical_) break;
  }
  if (!c->physical_) {
    error = Status::failure(Result::unsupported, "Vulkan: no Vulkan 1.1 device with a compute queue (" +
                                                     std::to_string(n) + " devices)");
    return nullptr;
  }
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue =
      vk_struct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  queue.queueFamilyIndex = c->queue_family_;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  // shaderFloat64 where the device has it: the GPU deformation then runs in double, as the CPU does.
  VkPhysicalDeviceFeatures has{};
  vkGetPhysicalDeviceFeatures(c->physical_, &has);
  VkPhysicalDeviceFeatures enabled{};
  enabled.shaderFloat64 = has.shaderFloat64;
  c->float64_ = has.shaderFloat64 == VK_TRUE;
  VkDeviceCreateInfo device = vk_struct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  device.queueCreateInfoCount = 1;
  device.pQueueCreateInfos = &queue;
  device.pEnabledFeatures = &enabled;
  if (VkResult r = vkCreateDevice(c->physical_, &device, nullptr, &c->device_); r != VK_SUCCESS) {
    error = failure("vkCreateDevice", r);
    return nullptr;
  }
  vkGetDeviceQueue(c->device_, c->queue_family_, 0, &c->queue_);
  return c;
}

std::unique_ptr<Context> Context::adopt(const HostDevice& host, Status& error) {
  if (!host.instance || !host.physical_device || !host.device || !host.queue) {
    error = Status::failure(Result::invalid_argument,
                            "Vulkan: the host's instance, physical device, device and queue are all needed");
    return nullptr;
  }
  std::unique_ptr<Context> c(ContextAccess::make());
  c->instance_ = host.instance;
  c->physical_ = host.physical_device;
  c->device_ = host.device;
  c->queue_family_ = host.queue_family;
  c->queue_ = host.queue;
  c->float64_ = host.shader_float64;
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(c->physical_, &props);
  c->device_name_ = props.deviceName;
  return c;
}

Context::~Context() {
  if (!owned_) return;
  if (device_) vkDestroyDevice(device_, nullptr);
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

// ---- shaders -----------------------------------------------------------------------------------

Shaders Shaders::built_in() {
  Shaders s;
  for (size_t i = 0; i < built::kShaders_count; ++i) {
    const detail::EmbeddedFile& b = built::kShaders[i];
    s.names.emplace_back(b.name);
    std::vector<uint32_t> words(b.size / 4);
    std::memcpy(words.data(), b.bytes, words.size() * 4);
    s.code.push_back(std::move(words));
  }
  return s;
}

Status Shaders::load(const std::string& folder, Shaders& out) {
  Shaders s;
  for (const std::string& name : built_in().names) {
    const std::string path = folder + "/" + name + ".spv";
    std::ifstream file(path, std::ios::binary);
    if (!file) return Status::failure(Result::file_not_found, path + ": cannot open it");
    const std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    uint32_t magic = 0;
    if (bytes.size() >= 4) std::memcpy(&magic, bytes.data(), 4);
    if (bytes.size() < 20 || bytes.size() % 4 != 0 || magic != 0x07230203u)
      return Status::failure(Result::unknown_format, path + ": not a SPIR-V module");
    std::vector<uint32_t> words(bytes.size() / 4);
    std::memcpy(words.data(), bytes.data(), bytes.size());
    s.names.push_back(name);
    s.code.push_back(std::move(words));
  }
  out = std::move(s);
  return {};
}

const std::vector<uint32_t>* Shaders::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &code[i];
  return nullptr;
}

// ---- one mesh ----------------------------------------------------------------------------------

namespace {

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize size = 0;
};

}  // namespace

struct ComputeMesh::Impl {
  VkDevice device = VK_NULL_HANDLE;
  Buffer storage[kStorageBindings];
  Buffer points[2];  // the beyond-the-talk point weights: A and B, swapped between passes
  Buffer params;
  VkDescriptorSetLayout set_layouts[2] = {};
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipelines[pipeline_count] = {};
  VkPipeline deform = VK_NULL_HANDLE;    // after upload_deformation
  std::vector<uint32_t> deform_code[2];  // deform.comp's SPIR-V: in double, in float
  gl::MeshParams pose{};                 // the deformation's fields of MeshParams
  size_t joint_capacity = 0;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet sets[2] = {};  // set 0 with (POINTS_IN, POINTS_OUT) = (B, A), and = (A, B)
  VkDescriptorSet uniforms = VK_NULL_HANDLE;
  VkCommandPool commands = VK_NULL_HANDLE;
  VkCommandBuffer command = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;

  ~Impl() {
    if (!device) return;
    vkDeviceWaitIdle(device);
    if (fence) vkDestroyFence(device, fence, nullptr);
    if (commands) vkDestroyCommandPool(device, commands, nullptr);
    if (pool) vkDestroyDescriptorPool(device, pool, nullptr);
    for (VkPipeline p : pipelines)
      if (p) vkDestroyPipeline(device, p, nullptr);
    if (deform) vkDestroyPipeline(device, deform, nullptr);
    if (layout) vkDestroyPipelineLayout(device, layout, nullptr);
    for (VkDescriptorSetLayout l : set_layouts)
      if (l) vkDestroyDescriptorSetLayout(device, l, nullptr);
    auto destroy = [&](Buffer& b) {
      if (b.buffer) vkDestroyBuffer(device, b.buffer, nullptr);
      if (b.memory) vkFreeMemory(device, b.memory, nullptr);
    };
    for (Buffer& b : storage) destroy(b);
    for (Buffer& b : points) destroy(b);
    destroy(params);
  }

  // A host-visible, coherent buffer of `bytes` (at least 16), mapped for its lifetime, holding `data`
  // (zeros without).
  Status make(const Context& c, Buffer& b, size_t bytes, const void* data, VkBufferUsageFlags usage) {
    b.size = std::max<VkDeviceSize>(bytes, 16);
    VkBufferCreateInfo info = vk_struct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
    info.size = b.size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (VkResult r = vkCreateBuffer(device, &info, nullptr, &b.buffer); r != VK_SUCCESS)
      return failure("vkCreateBuffer", r);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer, &req);
    VkPhysicalDeviceMemoryProperties mem;
    vkGetPhysicalDeviceMemoryProperties(c.physical_device(), &mem);
    const VkMemoryPropertyFlags want =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    uint32_t type = ~0u;
    for (uint32_t i = 0; i < mem.memoryTypeCount && type == ~0u; ++i)
      if ((req.memoryTypeBits & (1u << i)) && (mem.memoryTypes[i].propertyFlags & want) == want) type = i;
    if (type == ~0u)
      return Status::failure(Result::gpu_error,
                             "Vulkan: no host-visible coherent memory for the mesh's buffers");
    VkMemoryAllocateInfo alloc = vk_struct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    if (VkResult r = vkAllocateMemory(device, &alloc, nullptr, &b.memory); r != VK_SUCCESS)
      return failure("allocating " + std::to_string(b.size) + " bytes", r);
    vkBindBufferMemory(device, b.buffer, b.memory, 0);
    if (VkResult r = vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped); r != VK_SUCCESS)
      return failure("vkMapMemory", r);
    std::memset(b.mapped, 0, size_t(b.size));
    if (data && bytes) std::memcpy(b.mapped, data, bytes);
    return {};
  }

  Status make_pipelines(const Shaders& shaders) {
    VkDescriptorSetLayoutBinding ssbo[kStorageBindings];
    for (uint32_t i = 0; i < kStorageBindings; ++i)
      ssbo[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    const VkDescriptorSetLayoutBinding ubo{WR_UBO_MESH, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                           VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo info =
        vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    info.bindingCount = kStorageBindings;
    info.pBindings = ssbo;
    if (VkResult r = vkCreateDescriptorSetLayout(device, &info, nullptr, &set_layouts[0]); r != VK_SUCCESS)
      return failure("vkCreateDescriptorSetLayout", r);
    info.bindingCount = 1;
    info.pBindings = &ubo;
    if (VkResult r = vkCreateDescriptorSetLayout(device, &info, nullptr, &set_layouts[1]); r != VK_SUCCESS)
      return failure("vkCreateDescriptorSetLayout", r);
    VkPipelineLayoutCreateInfo layout_info =
        vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    layout_info.setLayoutCount = 2;
    layout_info.pSetLayouts = set_layouts;
    if (VkResult r = vkCreatePipelineLayout(device, &layout_info, nullptr, &layout); r != VK_SUCCESS)
      return failure("vkCreatePipelineLayout", r);
    for (int p = 0; p < pipeline_count; ++p) {
      const std::vector<uint32_t>* code = shaders.find(kPipelineShaders[p]);
      if (!code)
        return Status::failure(Result::invalid_argument,
                               std::string("Vulkan: no SPIR-V for ") + kPipelineShaders[p]);
      if (Status e = make_pipeline(*code, kPipelineShaders[p], pipelines[p]); !e) return e;
    }
    const char* deform_names[2] = {"deform.comp", "deform_float.comp"};
    for (int k = 0; k < 2; ++k)
      if (const std::vector<uint32_t>* code = shaders.find(deform_names[k])) deform_code[k] = *code;
    return {};
  }

  Status make_pipeline(const std::vector<uint32_t>& code, const char* name, VkPipeline& out) {
    VkShaderModuleCreateInfo module_info =
        vk_struct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    module_info.codeSize = code.size() * 4;
    module_info.pCode = code.data();
    VkShaderModule module;
    if (VkResult r = vkCreateShaderModule(device, &module_info, nullptr, &module); r != VK_SUCCESS)
      return failure(std::string("vkCreateShaderModule of ") + name, r);
    VkComputePipelineCreateInfo pipeline =
        vk_struct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    pipeline.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                      nullptr,
                      0,
                      VK_SHADER_STAGE_COMPUTE_BIT,
                      module,
                      "main",
                      nullptr};
    pipeline.layout = layout;
    const VkResult r = vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipeline, nullptr, &out);
    vkDestroyShaderModule(device, module, nullptr);
    if (r != VK_SUCCESS) return failure(std::string("building the pipeline of ") + name, r);
    return {};
  }

  // A new buffer of `bytes` holding `data` at storage binding `binding`, in both sets (the GPU is idle
  // between updates).
  Status replace(const Context& c, uint32_t binding, size_t bytes, const void* data) {
    Buffer& b = storage[binding];
    if (b.buffer) vkDestroyBuffer(device, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(device, b.memory, nullptr);
    b = Buffer{};
    if (Status e = make(c, b, bytes, data, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT); !e) return e;
    VkDescriptorBufferInfo info{b.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w[2];
    for (int s = 0; s < 2; ++s) {
      w[s] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
      w[s].dstSet = sets[s], w[s].dstBinding = binding, w[s].descriptorCount = 1,
      w[s].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w[s].pBufferInfo = &info;
    }
    vkUpdateDescriptorSets(device, 2, w, 0, nullptr);
    return {};
  }

  Status make_sets() {
    const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * kStorageBindings},
                                          {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
    VkDescriptorPoolCreateInfo info =
        vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    info.maxSets = 3;
    info.poolSizeCount = 2;
    info.pPoolSizes = sizes;
    if (VkResult r = vkCreateDescriptorPool(device, &info, nullptr, &pool); r != VK_SUCCESS)
      return failure("vkCreateDescriptorPool", r);
    const VkDescriptorSetLayout layouts[3] = {set_layouts[0], set_layouts[0], set_layouts[1]};
    VkDescriptorSet out[3];
    VkDescriptorSetAllocateInfo alloc =
        vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    alloc.descriptorPool = pool;
    alloc.descriptorSetCount = 3;
    alloc.pSetLayouts = layouts;
    if (VkResult r = vkAllocateDescriptorSets(device, &alloc, out); r != VK_SUCCESS)
      return failure("vkAllocateDescriptorSets", r);
    sets[0] = out[0];
    sets[1] = out[1];
    uniforms = out[2];
    std::vector<VkDescriptorBufferInfo> infos(2 * kStorageBindings + 1);
    std::vector<VkWriteDescriptorSet> writes;
    for (uint32_t s = 0; s < 2; ++s)
      for (uint32_t i = 0; i < kStorageBindings; ++i) {
        const Buffer* b = &storage[i];
        if (i == WR_SSBO_POINTS_IN) b = &points[s == 0 ? 1 : 0];
        if (i == WR_SSBO_POINTS_OUT) b = &points[s == 0 ? 0 : 1];
        VkDescriptorBufferInfo& bi = infos[s * kStorageBindings + i];
        bi = {b->buffer, 0, VK_WHOLE_SIZE};
        VkWriteDescriptorSet w = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        w.dstSet = sets[s], w.dstBinding = i, w.descriptorCount = 1,
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, w.pBufferInfo = &bi;
        writes.push_back(w);
      }
    infos.back() = {params.buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = uniforms, w.dstBinding = WR_UBO_MESH, w.descriptorCount = 1,
    w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    w.pBufferInfo = &infos.back();
    writes.push_back(w);
    vkUpdateDescriptorSets(device, uint32_t(writes.size()), writes.data(), 0, nullptr);
    return {};
  }

  Status make_commands(const Context& c) {
    VkCommandPoolCreateInfo info =
        vk_struct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    info.queueFamilyIndex = c.queue_family();
    if (VkResult r = vkCreateCommandPool(device, &info, nullptr, &commands); r != VK_SUCCESS)
      return failure("vkCreateCommandPool", r);
    VkCommandBufferAllocateInfo alloc =
        vk_struct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    alloc.commandPool = commands;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    if (VkResult r = vkAllocateCommandBuffers(device, &alloc, &command); r != VK_SUCCESS)
      return failure("vkAllocateCommandBuffers", r);
    VkFenceCreateInfo fence_info = vk_struct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    if (VkResult r = vkCreateFence(device, &fence_info, nullptr, &fence); r != VK_SUCCESS)
      return failure("vkCreateFence", r);
    return {};
  }
};

ComputeMesh::ComputeMesh(Context& context) : context_(&context) {}
ComputeMesh::~ComputeMesh() = default;

Status ComputeMesh::upload(const Topology& topology, std::span<const float> bias,
                           const StrainTopology* strain, const Shaders* shaders) {
  const size_t V = topology.vertex_count(), F = topology.face_count();
  if (V == 0 || F == 0) return Status::failure(Result::invalid_argument, "the mesh has no triangles");
  if (!bias.empty() && bias.size() != V)
    return Status::failure(Result::invalid_argument, "the bias has " + std::to_string(bias.size()) +
                                                         " values for " + std::to_string(V) + " vertices");
  if (strain && (strain->vertex_count() != V || strain->face_count() != F))
    return Status::failure(Result::invalid_argument, "the strain topology was built for another mesh");
  impl_.reset();
  auto impl = std::make_unique<Impl>();
  impl->device = context_->device();

  GpuTopologyData g;  // the GPU data contract (docs/gpu-contract.md)
  gpu_topology_data(topology, g);
  std::vector<gl::VertexIn> vertices(V);
  for (size_t v = 0; v < V; ++v) {
    gl::VertexIn& o = vertices[v];
    std::memset(&o, 0, sizeof o);
    o.rest[3] = bias.empty() ? 0.0f : bias[v];
    o.normal[3] = g.vertex_on_seam[v] ? 1.0f : 0.0f;
    o.tangent[3] = 1.0f;
    o.group = g.vertex_group[v];
    o.point = g.vertex_point[v];
  }
  GpuStrainData sd;
  if (strain && strain->measure() != Measure::area) gpu_strain_data(*strain, sd);
  const std::span<const uint32_t> indices = topology.indices();
  struct Upload {
    uint32_t binding;
    const void* data;
    size_t bytes;
  } uploads[] = {
      {WR_SSBO_VERTICES, vertices.data(), V * sizeof(gl::VertexIn)},
      {WR_SSBO_DEFORMED, nullptr, V * sizeof(gl::DeformedVertex)},
      {WR_SSBO_INDICES, indices.data(), indices.size_bytes()},
      {WR_SSBO_FACE_REST, g.face_rest.data(), g.face_rest.size() * 4},
      {WR_SSBO_FACE_WEIGHTS, nullptr, 2 * F * 4},
      {WR_SSBO_GROUP_OFFSETS, g.group_offsets.data(), g.group_offsets.size() * 4},
      {WR_SSBO_GROUP_CORNERS, g.group_corners.data(), g.group_corners.size() * 4},
      {WR_SSBO_GATHER_CORNERS, g.gather_corners.data(), g.gather_corners.size() * 4},
      {WR_SSBO_CORNER_WEIGHTS, g.corner_weights.data(), g.corner_weights.size() * 4},
      {WR_SSBO_FACE_INVERSE, g.face_inverse.data(), g.face_inverse.size() * 4},
      {WR_SSBO_CORNER_WEIGHTS16, g.corner_weights16.data(), g.corner_weights16.size() * 4},
      {WR_SSBO_VERTEX_WEIGHTS, nullptr, V * 4},
      {WR_SSBO_STRAIN_FACES, nullptr, 4 * F * 4},
      {WR_SSBO_TEMPORAL, nullptr, 2 * V * 4},
      {WR_SSBO_EDGES, sd.edges.data(), sd.edges.size() * 4},
      {WR_SSBO_FACE_UV, sd.face_uv.data(), sd.face_uv.size() * 4},
      {WR_SSBO_VERTEX_WEIGHTS_V, nullptr, V * 4},
  };
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  for (const Upload& u : uploads)
    if (Status e = impl->make(*context_, impl->storage[u.binding], u.bytes, u.data, usage); !e) return e;
  if (strain && strain->measure() == Measure::edge) {
    const Upload edge[] = {
        {WR_SSBO_EDGE_GROUPS, strain->edge_groups().data(), strain->edge_groups().size_bytes()},
        {WR_SSBO_EDGE_REPS, strain->edge_representatives().data(),
         strain->edge_representatives().size_bytes()},
        {WR_SSBO_EDGE_OFFSETS, strain->edge_offsets().data(), strain->edge_offsets().size_bytes()}};
    for (const Upload& u : edge)
      if (Status e = impl->make(*context_, impl->storage[u.binding], u.bytes, u.data, usage); !e) return e;
  }
  for (uint32_t i = 0; i < kStorageBindings;
       ++i)  // the rest (morphs, joints, tests' slots, unused measures): 16 bytes each
    if (!impl->storage[i].buffer && i != WR_SSBO_POINTS_IN && i != WR_SSBO_POINTS_OUT)
      if (Status e = impl->make(*context_, impl->storage[i], 0, nullptr, usage); !e) return e;
  for (Buffer& b : impl->points)
    if (Status e = impl->make(*context_, b, 2 * V * 4, nullptr, usage); !e) return e;
  if (Status e = impl->make(*context_, impl->params, sizeof(gl::MeshParams), nullptr,
                            VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
      !e)
    return e;
  const Shaders own = shaders ? Shaders{} : Shaders::built_in();
  if (Status e = impl->make_pipelines(shaders ? *shaders : own); !e) return e;
  if (Status e = impl->make_sets(); !e) return e;
  if (Status e = impl->make_commands(*context_); !e) return e;
  impl_ = std::move(impl);
  vertex_count_ = V;
  face_count_ = F;
  measure_ = strain ? strain->measure() : Measure::area;
  temporal_started_ = false;
  double_deform_ = false;
  smoothing_ = topology.smoothing();
  return {};
}

Status ComputeMesh::update(const float* deformed, size_t stride, const WeightSettings& settings) {
  if (!impl_)
    return Status::failure(Result::invalid_argument, "ComputeMesh::update before a successful upload");
  if (!stride) stride = 3 * sizeof(float);
  auto* out = static_cast<gl::DeformedVertex*>(impl_->storage[WR_SSBO_DEFORMED].mapped);
  for (size_t v = 0; v < vertex_count_; ++v) {
    const float* p =
        reinterpret_cast<const float*>(reinterpret_cast<const unsigned char*>(deformed) + v * stride);
    gl::DeformedVertex& d = out[v];
    d.position[0] = p[0];
    d.position[1] = p[1];
    d.position[2] = p[2];
    d.position[3] = 1.0f;
  }
  return run(settings, false);
}

Status ComputeMesh::upload_deformation(const DeformSource& s, DeformPrecision precision) {
  if (!impl_)
    return Status::failure(Result::invalid_argument,
                           "ComputeMesh::upload_deformation before a successful upload");
  Impl& m = *impl_;
  const size_t V = vertex_count_;
  auto wrong = [&](const char* what, size_t got, size_t want) {
    return Status::failure(Result::invalid_argument, std::string("DeformSource::") + what + " has " +
                                                         std::to_string(got) + " values, " +
                                                         std::to_string(want) + " expected for " +
                                                         std::to_string(V) + " vertices");
  };
  if (s.rest.size() != 3 * V) return wrong("rest", s.rest.size(), 3 * V);
  if (!s.normals.empty() && s.normals.size() != 3 * V) return wrong("normals", s.normals.size(), 3 * V);
  if (!s.tangents.empty() && s.tangents.size() != 4 * V) return wrong("tangents", s.tangents.size(), 4 * V);
  const bool skin = !s.joints.empty();
  if (skin && s.joints.size() != 8 * V) return wrong("joints", s.joints.size(), 8 * V);
  if (skin && s.joint_weights.size() != 8 * V) return wrong("joint_weights", s.joint_weights.size(), 8 * V);
  if (skin && s.influences.size() != V) return wrong("influences", s.influences.size(), V);
  if (s.morph_deltas.size() != size_t(s.morph_count) * 3 * V)
    return wrong("morph_deltas", s.morph_deltas.size(), size_t(s.morph_count) * 3 * V);
  uint32_t influences = 0;
  for (size_t v = 0; skin && v < V; ++v) {
    if (s.influences[v] != 0 && s.influences[v] != 4 && s.influences[v] != 8)
      return Status::failure(Result::invalid_argument, "DeformSource::influences[" + std::to_string(v) +
                                                           "] is " + std::to_string(s.influences[v]) +
                                                           " (0, 4 or 8)");
    influences = std::max(influences, s.influences[v]);
  }
  const bool in_double = precision == DeformPrecision::best && context_->shader_float64();
  const std::vector<uint32_t>& code = m.deform_code[in_double ? 0 : 1];
  if (code.empty())
    return Status::failure(Result::unsupported, std::string("Vulkan: no SPIR-V for ") +
                                                    (in_double ? "deform.comp" : "deform_float.comp"));
  if (m.deform) {
    vkDestroyPipeline(m.device, m.deform, nullptr);
    m.deform = VK_NULL_HANDLE;
  }
  if (Status e = m.make_pipeline(code, in_double ? "deform.comp" : "deform_float.comp", m.deform); !e)
    return e;
  // The VertexIn records keep what upload wrote (bias, group, point, seam) and get the rest data and skin.
  auto* records = static_cast<gl::VertexIn*>(m.storage[WR_SSBO_VERTICES].mapped);
  for (size_t v = 0; v < V; ++v) {
    gl::VertexIn& o = records[v];
    for (int k = 0; k < 3; ++k)
      o.rest[k] = s.rest[3 * v + k],
      o.normal[k] = s.normals.empty() ? (k == 2 ? 1.0f : 0.0f) : s.normals[3 * v + k];
    for (int k = 0; k < 3; ++k)
      o.tangent[k] = s.tangents.empty() ? (k == 0 ? 1.0f : 0.0f) : s.tangents[4 * v + k];
    o.tangent[3] = s.tangents.empty() || s.tangents[4 * v + 3] == 0.0f ? 1.0f : s.tangents[4 * v + 3];
    for (int k = 0; k < 4; ++k) {
      o.joints0[k] = skin ? s.joints[8 * v + k] : 0;
      o.joints1[k] = skin ? s.joints[8 * v + 4 + k] : 0;
      o.weights0[k] = skin ? s.joint_weights[8 * v + k] : 0.0f,
      o.weights1[k] = skin ? s.joint_weights[8 * v + 4 + k] : 0.0f;
    }
    o.influences = skin ? s.influences[v] : 0;
  }
  if (Status e =
          m.replace(*context_, WR_SSBO_MORPH_DELTAS, s.morph_deltas.size_bytes(), s.morph_deltas.data());
      !e)
    return e;
  if (Status e = m.replace(*context_, WR_SSBO_MORPH_WEIGHTS, std::max<size_t>(s.morph_count, 1) * 4, nullptr);
      !e)
    return e;
  m.pose = {};
  m.pose.morph_count = s.morph_count;
  m.pose.influences = influences;
  m.pose.inv_scale = 1.0f;
  double_deform_ = in_double;
  return {};
}

Status ComputeMesh::update(const Pose& pose, const WeightSettings& settings) {
  if (!impl_ || !impl_->deform)
    return Status::failure(Result::invalid_argument, "ComputeMesh::update(Pose) before upload_deformation");
  Impl& m = *impl_;
  if (pose.joint_matrices.size() % 16)
    return Status::failure(Result::invalid_argument, "Pose::joint_matrices holds " +
                                                         std::to_string(pose.joint_matrices.size()) +
                                                         " floats, not 16 a joint");
  const size_t J = pose.joint_matrices.size() / 16;
  if (J > m.joint_capacity || !m.joint_capacity) {
    m.joint_capacity = std::max<size_t>(J, 1);
    if (Status e = m.replace(*context_, WR_SSBO_JOINT_MATRICES, m.joint_capacity * 64, nullptr); !e) return e;
  }
  if (J) std::memcpy(m.storage[WR_SSBO_JOINT_MATRICES].mapped, pose.joint_matrices.data(), J * 64);
  auto* weights = static_cast<float*>(m.storage[WR_SSBO_MORPH_WEIGHTS].mapped);
  for (uint32_t t = 0; t < m.pose.morph_count; ++t)
    weights[t] = t < pose.morph_weights.size() ? pose.morph_weights[t] : 0.0f;
  m.pose.joint_count = uint32_t(J);
  m.pose.skinned = pose.skinned ? 1u : 0u;
  m.pose.inv_scale = pose.inv_scale;
  for (int k = 0; k < 3; ++k) m.pose.rest_origin[k] = pose.rest_origin[k];
  return run(settings, true);
}

Status ComputeMesh::run(const WeightSettings& settings, bool deform) {
  const StrainOptions& o = settings.strain;
  if (Status e = validate(o); !e) return e;
  if (settings.precision == Precision::compact && !o.plain())
    return Status::failure(Result::unsupported,
                           "--precision compact runs the talk's frame (no --measure, --iterations, --power "
                           "or --temporal-*)");
  if (o.measure != Measure::area && o.measure != measure_)
    return Status::failure(Result::unsupported,
                           "the " + std::string(o.measure == Measure::edge ? "edge" : "directional") +
                               " measure needs its strain topology at upload");
  const bool strain = !o.plain();
  const size_t V = vertex_count_, F = face_count_;
  Impl& m = *impl_;
  gl::MeshParams params{};
  if (deform) params = m.pose;
  params.vertex_count = uint32_t(V);
  params.face_count = uint32_t(F);
  params.smoothing = uint32_t(smoothing_);
  if (!deform) params.inv_scale = 1.0f;
  params.gain_stretch = settings.gain_stretch;
  params.gain_compress = settings.gain_compress;
  params.weight_path = WR_PATH_COMPUTE;
  params.strain = strain ? 1u : 0u;
  params.power = strain ? o.power : 1.0f;
  params.attack = strain ? o.attack : 0.0f;
  params.release = strain ? o.release : 0.0f;
  params.dt = settings.dt;
  params.temporal_started = temporal_started_ && o.temporal() ? 1u : 0u;
  params.channels = strain && o.measure == Measure::directional ? 2u : 1u;
  params.three = 3.0f;
  std::memcpy(m.params.mapped, &params, sizeof params);

  // The passes of one frame (docs/gpu-contract.md, "One frame, in order"), a barrier between each.
  VkCommandBuffer cb = m.command;
  vkResetCommandBuffer(cb, 0);
  VkCommandBufferBeginInfo begin =
      vk_struct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(cb, &begin);
  vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, m.layout, 1, 1, &m.uniforms, 0, nullptr);
  auto barrier = [&](VkAccessFlags dst, VkPipelineStageFlags stage) {
    VkMemoryBarrier b = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b.dstAccessMask = dst;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, stage, 0, 1, &b, 0, nullptr, 0, nullptr);
  };
  int bound_set = -1;
  // One dispatch over n elements with set 0 or 1 bound, then the barrier before the next pass.
  auto run_pipeline = [&](VkPipeline pipeline, size_t n, int set) {
    if (set != bound_set) {
      vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, m.layout, 0, 1, &m.sets[set], 0, nullptr);
      bound_set = set;
    }
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdDispatch(cb, uint32_t((n + WR_GROUP_SIZE - 1) / WR_GROUP_SIZE), 1, 1);
    barrier(VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  };
  auto pass = [&](Pipeline p, size_t n, int set) { run_pipeline(m.pipelines[p], n, set); };
  // sets[0] writes POINTS_OUT = A (reads POINTS_IN = B); sets[1] the other way round.
  if (deform) run_pipeline(m.deform, V, 0);
  const bool compact = settings.precision == Precision::compact;  // the talk's frame only (checked above)
  pass(compact ? face_weights_compact : face_weights, F, 0);
  if (!strain) {
    pass(compact ? gather_compact : gather, V, 0);
  } else {
    if (o.measure == Measure::directional) {
      pass(strain_directional, F, 0);
      pass(strain_directional_gather, V, 0);
    } else {
      pass(o.measure == Measure::edge ? strain_edge : gather, V, 0);
    }
    int a = 0;  // which of A (0) and B (1) holds the current point weights
    for (uint32_t i = 0; i < o.iterations; ++i) {
      const int set = a == 0 ? 1 : 0;  // reads a, writes the other
      pass(strain_faces, F, set);
      pass(strain_gather, V, set);
      a = 1 - a;
    }
    pass(strain_finish, V, a == 0 ? 1 : 0);
  }
  barrier(VK_ACCESS_HOST_READ_BIT, VK_PIPELINE_STAGE_HOST_BIT);
  vkEndCommandBuffer(cb);
  VkSubmitInfo submit = vk_struct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cb;
  vkResetFences(m.device, 1, &m.fence);
  if (VkResult r = vkQueueSubmit(context_->queue(), 1, &submit, m.fence); r != VK_SUCCESS)
    return failure("vkQueueSubmit", r);
  if (VkResult r = vkWaitForFences(m.device, 1, &m.fence, VK_TRUE, UINT64_MAX); r != VK_SUCCESS)
    return failure("vkWaitForFences", r);
  // A frame with smoothing leaves a history for the next; one without ends it (as TemporalState does).
  temporal_started_ = strain && o.temporal();
  channels_ = params.channels;
  return {};
}

Status ComputeMesh::read_weights(std::vector<float>& out) const {
  if (!impl_)
    return Status::failure(Result::invalid_argument, "ComputeMesh::read_weights before a successful upload");
  const auto* s = static_cast<const float*>(impl_->storage[WR_SSBO_VERTEX_WEIGHTS].mapped);
  if (channels_ == 1) {
    out.assign(s, s + vertex_count_);
    return {};
  }
  const auto* t = static_cast<const float*>(impl_->storage[WR_SSBO_VERTEX_WEIGHTS_V].mapped);
  out.resize(2 * vertex_count_);
  for (size_t v = 0; v < vertex_count_; ++v) out[2 * v] = s[v], out[2 * v + 1] = t[v];
  return {};
}

VkBuffer ComputeMesh::deformed_buffer() const {
  return impl_ ? impl_->storage[WR_SSBO_DEFORMED].buffer : VK_NULL_HANDLE;
}

VkBuffer ComputeMesh::weights_buffer() const {
  return impl_ ? impl_->storage[WR_SSBO_VERTEX_WEIGHTS].buffer : VK_NULL_HANDLE;
}

}  // namespace wr::vk
