// A Vulkan host of the GPU data contract (docs/gpu-contract.md), in one file and without the library's
// own Vulkan backend: the talk's frame, face_weights.comp then gather_weights.comp, on a bent grid,
// checked against the CPU core. What an engine does with its own device, buffers and frame graph.
//   wrinkles_vulkan_example SPIRV_FOLDER      (share/wrinkles/shaders/spirv in the install)
#include <vulkan/vulkan.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "wrinkles/gl/gpu_types.h"     // VertexIn, DeformedVertex, MeshParams (the shaders' records)
#include "wrinkles/gl/wrinkles_gpu.h"  // the WR_SSBO_* bindings, WR_GROUP_SIZE
#include "wrinkles/gpu_data.h"         // wr::gpu_topology_data: the per-mesh arrays
#include "wrinkles/weights.h"

#define CHECK(call)                                                                      \
  do {                                                                                   \
    if (VkResult r_ = (call); r_ != VK_SUCCESS) {                                        \
      std::fprintf(stderr, "vulkan example: %s failed (VkResult %d)\n", #call, int(r_)); \
      std::exit(1);                                                                      \
    }                                                                                    \
  } while (0)

namespace {

VkDevice device;
VkPhysicalDevice physical;

struct Buffer {
  VkBuffer buffer;
  VkDeviceMemory memory;
  void* data;
};

// A host-visible, coherent storage or uniform buffer holding `bytes` of `src` (zeros without).
Buffer make_buffer(size_t bytes, const void* src, VkBufferUsageFlags usage) {
  bytes = bytes < 16 ? 16 : bytes;
  Buffer b{};
  VkBufferCreateInfo info{
      VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, nullptr, 0, bytes, usage, VK_SHARING_MODE_EXCLUSIVE, 0, nullptr};
  CHECK(vkCreateBuffer(device, &info, nullptr, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, b.buffer, &req);
  VkPhysicalDeviceMemoryProperties props;
  vkGetPhysicalDeviceMemoryProperties(physical, &props);
  const VkMemoryPropertyFlags want =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  uint32_t type = 0;
  while (!((req.memoryTypeBits >> type) & 1u) || (props.memoryTypes[type].propertyFlags & want) != want)
    ++type;
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size, type};
  CHECK(vkAllocateMemory(device, &alloc, nullptr, &b.memory));
  CHECK(vkBindBufferMemory(device, b.buffer, b.memory, 0));
  CHECK(vkMapMemory(device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.data));
  std::memset(b.data, 0, bytes);
  if (src) std::memcpy(b.data, src, bytes);
  return b;
}

std::vector<uint32_t> read_spirv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(file)), {});
  if (bytes.empty() || bytes.size() % 4) {
    std::fprintf(stderr, "vulkan example: %s: not SPIR-V\n", path.c_str());
    std::exit(1);
  }
  std::vector<uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: wrinkles_vulkan_example SPIRV_FOLDER\n");
    return 2;
  }
  const std::string spirv = argv[1];

  // 1. The mesh: a 40 x 40 grid, and one frame of it bent and squashed. Any mesh the engine has.
  const uint32_t n = 40;
  std::vector<float> rest, deformed;
  std::vector<uint32_t> indices;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      const float u = float(x) / n, v = float(y) / n;
      rest.insert(rest.end(), {u, v, 0});
      deformed.insert(deformed.end(),
                      {u * (1 - 0.3f * v), v * (0.8f + 0.1f * std::sin(6 * u)), 0.2f * std::sin(3 * u)});
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x;
      indices.insert(indices.end(), {a, a + 1, a + n + 2, a, a + n + 2, a + n + 1});
    }
  const size_t V = rest.size() / 3, F = indices.size() / 3;
  wr::Topology topology;
  if (wr::Status s = wr::build_topology(topology, indices, rest.data(), V, 0); !s) {
    std::fprintf(stderr, "%s\n", s.message.c_str());
    return 1;
  }

  // 2. A Vulkan 1.1 device with a compute queue (an engine has its own; the validation layer comes
  // from VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation in the environment, as CI runs it).
  VkApplicationInfo app{
      VK_STRUCTURE_TYPE_APPLICATION_INFO, nullptr, "wrinkles example", 1, nullptr, 0, VK_API_VERSION_1_1};
  VkInstanceCreateInfo instance_info{
      VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, nullptr, 0, &app, 0, nullptr, 0, nullptr};
  VkInstance instance;
  CHECK(vkCreateInstance(&instance_info, nullptr, &instance));
  uint32_t count = 1;
  if (vkEnumeratePhysicalDevices(instance, &count, &physical) < 0 || count == 0) {
    std::fprintf(stderr, "no Vulkan device\n");
    return 1;
  }
  uint32_t family = 0, families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, nullptr);
  std::vector<VkQueueFamilyProperties> family_props(families);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, family_props.data());
  while (!(family_props[family].queueFlags & VK_QUEUE_COMPUTE_BIT)) ++family;
  const float priority = 1;
  VkDeviceQueueCreateInfo queue_info{
      VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, family, 1, &priority};
  VkDeviceCreateInfo device_info{
      VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, nullptr, 0, 1, &queue_info, 0, nullptr, 0, nullptr, nullptr};
  CHECK(vkCreateDevice(physical, &device_info, nullptr, &device));
  VkQueue queue;
  vkGetDeviceQueue(device, family, 0, &queue);

  // 3. The buffers of the contract's table that the two passes bind. Per mesh, once: the vertex
  // records (group, bias), indices, and the arrays of wr::gpu_topology_data. Per frame: the deformed
  // positions (the engine's skinning output) and the MeshParams.
  wr::GpuTopologyData g;
  wr::gpu_topology_data(topology, g);
  std::vector<wr::gl::VertexIn> vertices(V);
  std::vector<wr::gl::DeformedVertex> positions(V);
  for (size_t v = 0; v < V; ++v) {
    std::memset(&vertices[v], 0, sizeof vertices[v]);
    vertices[v].group = g.vertex_group[v];  // rest[3] = 0: no rest-pose bias
    std::memset(&positions[v], 0, sizeof positions[v]);
    for (int k = 0; k < 3; ++k) positions[v].position[k] = deformed[3 * v + k];
    positions[v].position[3] = 1;
  }
  struct Binding {
    uint32_t binding;
    const void* data;
    size_t bytes;
  } bindings[] = {
      {WR_SSBO_VERTICES, vertices.data(), V * sizeof(wr::gl::VertexIn)},
      {WR_SSBO_DEFORMED, positions.data(), V * sizeof(wr::gl::DeformedVertex)},
      {WR_SSBO_INDICES, indices.data(), indices.size() * 4},
      {WR_SSBO_FACE_REST, g.face_rest.data(), g.face_rest.size() * 4},
      {WR_SSBO_FACE_WEIGHTS, nullptr, 2 * F * 4},
      {WR_SSBO_GROUP_OFFSETS, g.group_offsets.data(), g.group_offsets.size() * 4},
      {WR_SSBO_GATHER_CORNERS, g.gather_corners.data(), g.gather_corners.size() * 4},
      {WR_SSBO_CORNER_WEIGHTS, g.corner_weights.data(), g.corner_weights.size() * 4},
      {WR_SSBO_VERTEX_WEIGHTS, nullptr, V * 4},
      {WR_SSBO_POINTS_OUT, nullptr, 2 * V * 4},  // statically used by the gather, so in the layout
  };
  std::vector<Buffer> buffers;
  std::vector<VkDescriptorSetLayoutBinding> layout_bindings;
  for (const Binding& b : bindings) {
    buffers.push_back(make_buffer(b.bytes, b.data, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
    layout_bindings.push_back(
        {b.binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  }
  wr::gl::MeshParams params{};
  params.vertex_count = uint32_t(V);
  params.face_count = uint32_t(F);
  params.gain_stretch = params.gain_compress = params.power = params.inv_scale = 1;
  params.three = 3, params.weight_path = WR_PATH_COMPUTE,
  params.channels = 1;  // strain = 0: the talk's frame
  const Buffer mesh_params = make_buffer(sizeof params, &params, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);

  // 4. Set 0: the storage buffers at their WR_SSBO_* numbers; set 1: MeshParams at WR_UBO_MESH.
  VkDescriptorSetLayout set_layouts[2];
  VkDescriptorSetLayoutCreateInfo set0{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, nullptr, 0,
                                       uint32_t(layout_bindings.size()), layout_bindings.data()};
  CHECK(vkCreateDescriptorSetLayout(device, &set0, nullptr, &set_layouts[0]));
  const VkDescriptorSetLayoutBinding ubo{WR_UBO_MESH, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                                         VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo set1{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, nullptr, 0, 1,
                                       &ubo};
  CHECK(vkCreateDescriptorSetLayout(device, &set1, nullptr, &set_layouts[1]));
  VkPipelineLayoutCreateInfo layout_info{
      VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, nullptr, 0, 2, set_layouts, 0, nullptr};
  VkPipelineLayout layout;
  CHECK(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout));
  const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, uint32_t(buffers.size())},
                                        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
  VkDescriptorPoolCreateInfo pool_info{
      VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, nullptr, 0, 2, 2, sizes};
  VkDescriptorPool pool;
  CHECK(vkCreateDescriptorPool(device, &pool_info, nullptr, &pool));
  VkDescriptorSet sets[2];
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, nullptr, pool, 2,
                                    set_layouts};
  CHECK(vkAllocateDescriptorSets(device, &alloc, sets));
  std::vector<VkDescriptorBufferInfo> infos;
  for (const Buffer& b : buffers) infos.push_back({b.buffer, 0, VK_WHOLE_SIZE});
  infos.push_back({mesh_params.buffer, 0, VK_WHOLE_SIZE});
  std::vector<VkWriteDescriptorSet> writes;
  for (size_t i = 0; i < buffers.size(); ++i)
    writes.push_back({VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, sets[0], bindings[i].binding, 0, 1,
                      VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, nullptr, &infos[i], nullptr});
  writes.push_back({VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, sets[1], WR_UBO_MESH, 0, 1,
                    VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, nullptr, &infos.back(), nullptr});
  vkUpdateDescriptorSets(device, uint32_t(writes.size()), writes.data(), 0, nullptr);

  // 5. The two pipelines, from the shipped SPIR-V.
  VkPipeline pipelines[2];
  const char* names[2] = {"face_weights.comp.spv", "gather_weights.comp.spv"};
  for (int i = 0; i < 2; ++i) {
    const std::vector<uint32_t> code = read_spirv(spirv + "/" + names[i]);
    VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, nullptr, 0,
                                         code.size() * 4, code.data()};
    VkShaderModule module;
    CHECK(vkCreateShaderModule(device, &module_info, nullptr, &module));
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
                                     nullptr,
                                     0,
                                     {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0,
                                      VK_SHADER_STAGE_COMPUTE_BIT, module, "main", nullptr},
                                     layout,
                                     VK_NULL_HANDLE,
                                     0};
    CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipelines[i]));
    vkDestroyShaderModule(device, module, nullptr);
  }

  // 6. One frame: faces over F, a barrier, the gather over V, a barrier for the host's read.
  VkCommandPoolCreateInfo command_pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, nullptr, 0, family};
  VkCommandPool command_pool;
  CHECK(vkCreateCommandPool(device, &command_pool_info, nullptr, &command_pool));
  VkCommandBufferAllocateInfo command_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr,
                                           command_pool, VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
  VkCommandBuffer cb;
  CHECK(vkAllocateCommandBuffers(device, &command_info, &cb));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, nullptr,
                                 VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT, nullptr};
  CHECK(vkBeginCommandBuffer(cb, &begin));
  vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 2, sets, 0, nullptr);
  VkMemoryBarrier to_shader{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                            VK_ACCESS_SHADER_READ_BIT};
  VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_ACCESS_HOST_READ_BIT};
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines[0]);
  vkCmdDispatch(cb, uint32_t((F + WR_GROUP_SIZE - 1) / WR_GROUP_SIZE), 1, 1);
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                       &to_shader, 0, nullptr, 0, nullptr);
  vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines[1]);
  vkCmdDispatch(cb, uint32_t((V + WR_GROUP_SIZE - 1) / WR_GROUP_SIZE), 1, 1);
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host,
                       0, nullptr, 0, nullptr);
  CHECK(vkEndCommandBuffer(cb));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO, nullptr, 0, nullptr, nullptr, 1, &cb, 0, nullptr};
  CHECK(vkQueueSubmit(queue, 1, &submit, VK_NULL_HANDLE));
  CHECK(vkQueueWaitIdle(queue));

  // 7. The weights (what the engine's shading would bind), against the CPU core: the same bits.
  const auto* gpu = static_cast<const float*>(buffers[8].data);
  std::vector<float> cpu(V);
  wr::WeightScratch scratch(topology, 1);
  wr::compute_weights(cpu, {}, topology, deformed.data(), 0, {}, scratch);
  size_t differ = 0;
  float largest = 0;
  for (size_t v = 0; v < V; ++v) differ += gpu[v] != cpu[v], largest = std::fmax(largest, std::fabs(cpu[v]));
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physical, &props);
  std::printf(
      "vulkan example: %zu vertices, %zu faces on %s; weights up to %.3f; %zu differ from the CPU core\n", V,
      F, props.deviceName, double(largest), differ);

  vkDestroyCommandPool(device, command_pool, nullptr);
  for (VkPipeline p : pipelines) vkDestroyPipeline(device, p, nullptr);
  vkDestroyDescriptorPool(device, pool, nullptr);
  vkDestroyPipelineLayout(device, layout, nullptr);
  for (VkDescriptorSetLayout l : set_layouts) vkDestroyDescriptorSetLayout(device, l, nullptr);
  buffers.push_back(mesh_params);
  for (const Buffer& b : buffers) {
    vkDestroyBuffer(device, b.buffer, nullptr);
    vkFreeMemory(device, b.memory, nullptr);
  }
  vkDestroyDevice(device, nullptr);
  vkDestroyInstance(instance, nullptr);
  return differ == 0 && largest > 0.05f ? 0 : 1;
}
