// `wrinkles weights`: the dynamic wrinkle weight of every vertex of every deformed mesh instance of a
// glTF file at one time, as CSV (node,primitive,vertex,weight).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "args.h"
#include "cli.h"
#include "commands.h"
#include "mesh_data.h"
#include "wrinkles/gl/context.h"
#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/atomic_file.h"
#include "character.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#ifdef WRINKLES_HAVE_VULKAN
#include "wrinkles/vk/compute.h"
#endif

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles weights FILE.gltf|FILE.glb [--animation NAME|INDEX] [--time SECONDS]\n"
    "                        [--smoothing angle|uniform|none|vertex-index] [--weld-epsilon E]\n"
    "                        [--gain-stretch G] [--gain-compress G] [--bias-from-color r|g|b|a]\n"
    "                        [--threads N] [--device cpu|gl-geometry|gl-compute|gl-texture|vulkan]\n"
    "                        [--precision exact|compact] [--out FILE.csv]\n"
    "                        [--node NAME|INDEX]... [--measure area|edge|directional] [--iterations N]\n"
    "                        [--power G] [--temporal-attack SECONDS] [--temporal-release SECONDS] [--step SECONDS]\n"
    "Writes node,primitive,vertex,weight for every vertex of every skinned or morphed mesh instance at\n"
    "that time (s > 0 compress, s < 0 stretch). Defaults: the first animation (none: the file's pose),\n"
    "time 0, angle smoothing, exact welding, gains 1, bias from _WRINKLE_BIAS when present, the CPU core.\n"
    "--device gl-* computes them on the GPU (headless OpenGL 4.5) by that path and reads them back\n"
    "(gl-texture: the blurred UV-space weights sampled at each vertex's UV); --device vulkan runs the\n"
    "compute pipeline on a Vulkan 1.1 device (the mesh deformed there too). Without --out the CSV goes\n"
    "to standard output; with it, the file is written atomically. --node (repeatable) keeps only the\n"
    "deformed nodes named. Beyond the talk (the CPU core, gl-compute and vulkan):\n"
    "--measure edge (welded edge lengths)\n"
    "or directional (the UV tangents: columns weight_u,weight_v; needs TEXCOORD_0), --iterations N of\n"
    "smoothing, --power G after the gains, and temporal smoothing with attack and release time constants:\n"
    "then the weights are simulated from t = 0 to --time at --step (default 1/60 s, the last step\n"
    "possibly shorter), so the result never depends on how the time was reached.\n"
    "--precision compact reads 16-bit corner weights and rest areas (about a fifth fewer bytes a\n"
    "triangle, within 2e-4 of exact on real files; the talk's frame on cpu, gl-compute and vulkan).\n";

int fail(const std::string& message, int code = 1) { return report("weights", message, code); }

struct WeightsOptions {
  std::string file, animation_name, out_path;
  float time = 0, eps = 0, gain_stretch = 1, gain_compress = 1;
  bool time_given = false;
  Smoothing smoothing = Smoothing::angle;
  io::BiasSource bias = io::BiasSource::attribute;
  unsigned threads = 0;
  std::string device = "cpu";
  std::vector<std::string> node_names;
  StrainOptions strain;    // beyond the talk; default: the talk's
  float step = 1.0f / 60;  // the temporal simulation's step
  Precision precision = Precision::exact;
};

// The times a temporal simulation visits (io::simulation_times).
std::vector<float> simulation_times(const WeightsOptions& o) {
  return io::simulation_times(o.time, o.step, o.strain.temporal());
}

constexpr size_t kMaxSimulationSteps = 1000000;

// One option into `o`; false (and the message printed) when its value is bad.
bool weights_option(const std::string& a, const char* v, WeightsOptions& o) {
  auto number = [&](float& dst, float lo, float hi) { return number_option("weights", a, v, dst, lo, hi); };
  bool ok = true;
  if (strain_option("weights", a, v, o.strain, o.step, ok)) return ok;
  if (a == "--animation")
    o.animation_name = v;
  else if (a == "--time") {
    o.time_given = true;
    return number(o.time, 0, kMaxTime);
  } else if (a == "--weld-epsilon")
    return number(o.eps, 0, 1e30f);
  else if (a == "--gain-stretch")
    return number(o.gain_stretch, -1e6f, 1e6f);
  else if (a == "--gain-compress")
    return number(o.gain_compress, -1e6f, 1e6f);
  else if (a == "--smoothing")
    return enum_option("weights", a, v, o.smoothing);
  else if (a == "--precision")
    return enum_option("weights", a, v, o.precision);
  else if (a == "--bias-from-color") {
    const std::string channel = std::string("color.") + v;  // the table's color.r .. color.a
    if (!parse_name(channel, o.bias) || o.bias < io::BiasSource::color_r) {
      fail("--bias-from-color must be r, g, b or a, got '" + std::string(v) + "'", 2);
      return false;
    }
  } else if (a == "--threads") {
    float t;
    if (!parse_float(v, t) || t < 1 || t > 256 || t != float(unsigned(t))) {
      fail("--threads must be a whole number in [1, 256]", 2);
      return false;
    }
    o.threads = unsigned(t);
  } else if (a == "--device") {
    o.device = v;
    if (o.device != "cpu" && o.device != "gl-geometry" && o.device != "gl-compute" &&
        o.device != "gl-texture" && o.device != "vulkan")
      return fail("--device must be cpu, gl-geometry, gl-compute, gl-texture or vulkan, got '" + o.device +
                      "'",
                  2),
             false;
  } else if (a == "--out") {
    o.out_path = v;
    if (!output_named_as(o.out_path, ".csv")) {
      fail("--out " + o.out_path + ": the weights are CSV (the name must end in .csv)", 2);
      return false;
    }
  } else if (a == "--node")
    o.node_names.push_back(v);
  else {
    fail("unknown option '" + a + "' (try --help)", 2);
    return false;
  }
  return true;
}

// The deformed nodes to weigh: every one, or those --node names; -1 to go on, else the exit code.
int chosen_nodes(const WeightsOptions& o, const io::Scene& scene, std::vector<int>& nodes) {
  nodes = io::deformed_instances(scene);
  if (o.node_names.empty()) return -1;
  std::vector<int> chosen;
  for (const std::string& name : o.node_names) {
    const int n = io::find_mesh_node(scene, name);
    if (n < 0)
      return fail(o.file + ": --node " + name +
                  ": no mesh node named or numbered so (mesh nodes: " + io::mesh_node_names(scene) + ")");
    if (std::find(nodes.begin(), nodes.end(), n) == nodes.end())
      return fail(o.file + ": --node " + name + ": nodes[" + std::to_string(n) +
                  "] is neither skinned nor morphed, so it has no dynamic weights");
    if (std::find(chosen.begin(), chosen.end(), n) == chosen.end()) chosen.push_back(n);
  }
  std::sort(chosen.begin(), chosen.end());
  nodes = chosen;
  return -1;
}

// The GPU, when --device asks for one.
struct WeightsGpu {
  std::unique_ptr<gl::Context> context;
  gl::Renderer renderer;
  gl::WeightPath path = gl::WeightPath::compute;
#ifdef WRINKLES_HAVE_VULKAN
  std::unique_ptr<vk::Context> vulkan;
  vk::Shaders shaders;  // WRINKLES_VULKAN_SHADERS: SPIR-V from a folder instead of the built-in
  bool own_shaders = false;
#endif
};

// The node's positions at time t, deformed on the CPU (evaluate_pose, deform_instance, concatenated
// in the instance's vertex order); the buffers are reused from call to call.
struct Deformer {
  io::Pose pose;
  std::vector<std::vector<float>> per_primitive;
  std::vector<float> positions;
  const float* at(const io::Scene& scene, int animation, int node, float t) {
    io::evaluate_pose(scene, animation, t, pose);
    io::deform_instance(scene, node, pose, per_primitive);
    io::concatenate(per_primitive, positions);
    return positions.data();
  }
};

// The beyond-the-talk measure's per-mesh data for the node (its TEXCOORD_0 for the directional measure).
Status node_strain(const WeightsOptions& o, const io::Scene& scene, const io::InstanceMesh& inst,
                   const Topology& topology, StrainTopology& strain) {
  const std::vector<float> uvs =
      o.strain.measure == Measure::directional ? io::instance_uvs(scene, inst) : std::vector<float>{};
  return build_strain(strain, topology, inst.rest.data(), 0, uvs.empty() ? nullptr : uvs.data(),
                      o.strain.measure);
}

#ifdef WRINKLES_HAVE_VULKAN
// One node's weights by the Vulkan compute pipeline, the mesh deformed on the GPU at each simulation
// time (in double where the device has shaderFloat64; WRINKLES_VULKAN_DEFORM=float asks for the float
// variant); -1 to go on, else the exit code.
int vulkan_weights(const WeightsOptions& o, const io::Scene& scene, int animation, int node,
                   const io::InstanceMesh& inst, const Topology& topology, WeightsGpu& g,
                   std::vector<float>& weights) {
  StrainTopology strain;
  const bool measured = o.strain.measure != Measure::area;
  if (measured)
    expect_valid(node_strain(o, scene, inst, topology, strain));  // the CPU pass checked TEXCOORD_0
  vk::ComputeMesh mesh(*g.vulkan);
  const std::string where = o.file + ": nodes[" + std::to_string(node) + "]: --device vulkan: ";
  if (Status error = mesh.upload(topology, inst.bias, measured ? &strain : nullptr,
                                 g.own_shaders ? &g.shaders : nullptr);
      !error)
    return fail(where + error.message);
  const gl::MeshData data = gl::make_mesh_data(scene, inst, topology);
  const vk::DeformSource source{.rest = data.rest,
                                .normals = data.normals,
                                .tangents = data.tangents,
                                .joints = data.joints,
                                .joint_weights = data.joint_weights,
                                .influences = data.influences,
                                .morph_count = data.morph_count,
                                .morph_deltas = data.morph_deltas};
  const char* precision = std::getenv("WRINKLES_VULKAN_DEFORM");
  const bool in_float = precision && std::strcmp(precision, "float") == 0;
  if (Status error = mesh.upload_deformation(
          source, in_float ? vk::DeformPrecision::float32 : vk::DeformPrecision::best);
      !error)
    return fail(where + error.message);
  vk::WeightSettings settings{.gain_stretch = o.gain_stretch,
                              .gain_compress = o.gain_compress,
                              .strain = o.strain,
                              .precision = o.precision};
  static_assert(sizeof(io::Mat4) == 16 * sizeof(float));
  float previous = 0;
  for (const float t : simulation_times(o)) {  // the same frames as the CPU's
    io::Pose at;
    io::evaluate_pose(scene, animation, t, at);
    const io::SkinningPose skin = io::skinning_pose(scene, node, at);
    vk::Pose pose{.skinned = skin.skinned,
                  .joint_matrices = {skin.joint_matrices.empty() ? nullptr : skin.joint_matrices[0].data(),
                                     16 * skin.joint_matrices.size()},
                  .inv_scale = skin.inv_scale,
                  .morph_weights = at.morph[size_t(node)]};
    for (int k = 0; k < 3; ++k) pose.rest_origin[k] = skin.rest_origin[k];
    settings.dt = t - previous;
    previous = t;
    if (Status error = mesh.update(pose, settings); !error) return fail(where + error.message);
  }
  if (Status error = mesh.read_weights(weights); !error) return fail(where + error.message);
  if (g.vulkan->validation_messages())
    return fail(where + "the validation layer reported " + std::to_string(g.vulkan->validation_messages()) +
                " problems; the first: " + g.vulkan->first_validation_message());
  return -1;
}
#endif

// The beyond-the-talk weights of one node on the CPU: every simulation time in turn (temporal smoothing), or the
// one time; -1 to go on, else the exit code.
int strain_weights(const WeightsOptions& o, const io::Scene& scene, int animation, int node,
                   const io::InstanceMesh& inst, const Topology& topology, ThreadPool& pool,
                   std::vector<float>& weights, FrameStats& stats) {
  StrainTopology strain;
  if (Status error = node_strain(o, scene, inst, topology, strain); !error)
    return fail(o.file + ": nodes[" + std::to_string(node) + "]: " + error.message);
  StrainScratch scratch(topology, strain, pool.size());
  TemporalState temporal;
  weights.resize(inst.vertex_count() * strain.channels());
  Deformer deformer;
  float previous = 0;
  for (const float t : simulation_times(o)) {
    stats = compute_strain(weights, topology, strain, deformer.at(scene, animation, node, t), 0,
                           {.gain_stretch = o.gain_stretch,
                            .gain_compress = o.gain_compress,
                            .bias = inst.bias.empty() ? nullptr : inst.bias.data()},
                           o.strain, scratch, &temporal, t - previous, &pool);
    previous = t;
  }
  return -1;
}

// One node's weights, appended to the CSV; -1 to go on, else the exit code.
int weigh_node(const WeightsOptions& o, const io::Scene& scene, int animation, const io::Pose& pose, int node,
               ThreadPool& pool, WeightsGpu& g, std::vector<std::string>& warnings, std::string& csv) {
  const io::InstanceMesh inst = io::make_instance_mesh(scene, node, o.bias, warnings);
  Topology topology;
  const Status status = build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0,
                                       {.smoothing = o.smoothing, .weld_epsilon = o.eps});
  if (!status) return fail(o.file + ": nodes[" + std::to_string(node) + "]: " + status.message);
  std::vector<float> weights(inst.vertex_count());
  FrameStats stats;
  if (!o.strain.plain()) {
    if (const int r = strain_weights(o, scene, animation, node, inst, topology, pool, weights, stats); r >= 0)
      return r;
  } else {
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(scene, node, pose, per_primitive);
    std::vector<float> deformed;
    io::concatenate(per_primitive, deformed);
    WeightScratch scratch(topology, pool.size());
    stats = compute_weights(weights, {}, topology, deformed.data(), 0,
                            {.gain_stretch = o.gain_stretch,
                             .gain_compress = o.gain_compress,
                             .bias = inst.bias.empty() ? nullptr : inst.bias.data(),
                             .precision = o.precision},
                            scratch, &pool);
  }
#ifdef WRINKLES_HAVE_VULKAN
  if (g.vulkan)
    if (const int r = vulkan_weights(o, scene, animation, node, inst, topology, g, weights); r >= 0) return r;
#endif
  if (g.context) {
    // The same instance deformed and weighted on the GPU; the CPU pass above still counts
    // non-finite positions for the warning.
    gl::GpuMesh mesh;
    if (Status error = mesh.upload(gl::make_mesh_data(scene, inst, topology), topology); !error)
      return fail(o.file + ": nodes[" + std::to_string(node) + "]: " + error.message);
    if (o.strain.measure != Measure::area) {  // the CPU pass above checked TEXCOORD_0
      StrainTopology strain;
      expect_valid(node_strain(o, scene, inst, topology, strain));
      if (Status error = mesh.upload_strain(strain); !error)
        return fail(o.file + ": nodes[" + std::to_string(node) + "]: " + error.message);
    }
    gl::WeightSettings settings{.path = g.path,
                                .gain_stretch = o.gain_stretch,
                                .gain_compress = o.gain_compress,
                                .strain = o.strain,
                                .precision = o.precision};
    float previous = 0;
    for (const float t : simulation_times(o)) {  // the same frames as the CPU's
      io::Pose at;
      io::evaluate_pose(scene, animation, t, at);
      mesh.set_pose(gl::skin_pose(io::skinning_pose(scene, node, at)), at.morph[size_t(node)]);
      settings.dt = t - previous;
      previous = t;
      if (Status refused = g.renderer.update_weights(mesh, settings); !refused)
        return fail("--device " + o.device + ": " + refused.message, 2);
    }
    g.renderer.read_vertex_weights(mesh, weights);
    if (!g.context->check_errors("computing weights"))
      return fail("--device " + o.device + ": the GL reported an error");
  }
  if (stats.nonfinite_positions)
    warnings.push_back("nodes[" + std::to_string(node) + "]: " + std::to_string(stats.nonfinite_positions) +
                       " deformed positions are not finite");
  const bool two = o.strain.measure == Measure::directional;
  char line[128];
  // Rows in the file's order: row k holds the weight of the instance vertex that is file vertex k
  // (load_gltf reorders vertices for the kernel).
  const std::vector<uint32_t> order = io::file_order(scene, inst);
  for (size_t p = 0; p + 1 < inst.first_vertex.size(); ++p)
    for (uint32_t k = inst.first_vertex[p]; k < inst.first_vertex[p + 1]; ++k) {
      const uint32_t v = order[k];
      if (two)
        std::snprintf(line, sizeof line, "%d,%zu,%u,%.9g,%.9g\n", node, p, k - inst.first_vertex[p],
                      double(weights[2 * v]), double(weights[2 * v + 1]));
      else
        std::snprintf(line, sizeof line, "%d,%zu,%u,%.9g\n", node, p, k - inst.first_vertex[p],
                      double(weights[v]));
      csv += line;
    }
  return -1;
}

// The CSV to standard output, or atomically to --out.
int write_csv(const WeightsOptions& o, const std::string& csv) {
  if (o.out_path.empty()) {
    std::fwrite(csv.data(), 1, csv.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
  }
  io::AtomicFile out(o.out_path);
  if (!out.ok()) return fail(out.error().message);
  if (std::fwrite(csv.data(), 1, csv.size(), out.file()) != csv.size())
    return fail(o.out_path + ": write failed (" + std::strerror(errno) + ")");
  if (Status error = out.commit(); !error) return fail(error.message);
  const size_t rows = size_t(std::count(csv.begin(), csv.end(), '\n')) - 1;
  std::printf("wrinkles weights: wrote %s (%zu vertices)\n", o.out_path.c_str(), rows);
  return 0;
}

}  // namespace

const CommandSpec& weights_command() {
  static const CommandSpec spec{
      "weights",
      "per-vertex dynamic wrinkle weights of a glTF character at a time, as CSV",
      kUsage,
      {"--animation", "--time", "--weld-epsilon", "--gain-stretch", "--gain-compress", "--smoothing",
       "--bias-from-color", "--threads", "--device", "--out", "--node", "--measure", "--iterations",
       "--power", "--temporal-attack", "--temporal-release", "--step", "--precision"},
      {},
      true};
  return spec;
}

int weights(int argc, char** argv) {
  WeightsOptions o;
  CommandLine cl(weights_command());
  if (const int r = cl.parse(argc, argv); r >= 0) return r;
  o.file = cl.file();
  for (const auto& [a, value] : cl.options())
    if (!weights_option(a, value.c_str(), o)) return 2;
  if (o.file.empty()) return fail("no input file (try --help)", 2);
  if (Status error = validate(o.strain); !error) return fail(error.message, 2);
  if (o.precision == Precision::compact &&
      (!o.strain.plain() || (o.device != "cpu" && o.device != "gl-compute" && o.device != "vulkan")))
    return fail(
        "--precision compact runs the talk's frame (no --measure, --iterations, --power or --temporal-*) on "
        "the CPU core and the compute path (--device cpu, gl-compute or vulkan)",
        2);
  if (!o.strain.plain() && o.device != "cpu" && o.device != "gl-compute" && o.device != "vulkan")
    return fail(
        "--measure, --iterations, --power and --temporal-* run on the CPU core and the compute path (--device cpu, gl-compute or vulkan)",
        2);
#ifndef WRINKLES_HAVE_VULKAN
  if (o.device == "vulkan")
    return fail(
        "--device vulkan: this build has no Vulkan backend (it needs libvulkan-dev and glslang-tools)", 2);
#endif
  if (o.strain.temporal() && double(o.time) / double(o.step) > double(kMaxSimulationSteps))
    return fail("--time / --step is " + std::to_string(size_t(double(o.time) / double(o.step))) +
                    " steps of temporal simulation; at most " + std::to_string(kMaxSimulationSteps),
                2);

  io::Scene scene;
  if (Status error = io::load_gltf(o.file, scene); !error) return fail(error.message);
  int animation = scene.animations.empty() ? -1 : 0;
  if (scene.animations.empty() && o.time_given && o.time > 0)
    std::fprintf(stderr, "wrinkles weights: warning: %s has no animations: --time %g gives the rest pose\n",
                 o.file.c_str(), double(o.time));
  if (!o.animation_name.empty()) {
    animation = find_animation(scene, o.animation_name);
    if (animation < 0)
      return fail(o.file + ": no animation named or numbered '" + o.animation_name + "' (" +
                  std::to_string(scene.animations.size()) + " animations)");
  }
  io::Pose pose;
  io::evaluate_pose(scene, animation, o.time, pose);
  ThreadPool pool(o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency()));
  WeightsGpu g;
#ifdef WRINKLES_HAVE_VULKAN
  if (o.device == "vulkan") {
    // WRINKLES_VULKAN_VALIDATION=1: the Khronos validation layer on, and any message it gives an error;
    // WRINKLES_VULKAN_SHADERS=DIR: the pipeline's SPIR-V from DIR/NAME.spv (e.g. built from the HLSL).
    const char* validation = std::getenv("WRINKLES_VULKAN_VALIDATION");
    Status error;
    g.vulkan = vk::Context::create(error, {.validation = validation && std::strcmp(validation, "1") == 0});
    if (!g.vulkan) return fail("--device vulkan: " + error.message);
    if (const char* folder = std::getenv("WRINKLES_VULKAN_SHADERS"); folder && *folder) {
      if (error = vk::Shaders::load(folder, g.shaders); !error)
        return fail("--device vulkan: WRINKLES_VULKAN_SHADERS: " + error.message);
      g.own_shaders = true;
    }
  }
#endif
  if (o.device != "cpu" && o.device != "vulkan") {
    parse_name(o.device.substr(3), g.path);  // "gl-" and a weight path
    Status error;
    g.context = gl::Context::create_headless(error, {.debug = false});
    if (!g.context) return fail("--device " + o.device + ": no GPU context: " + error.message);
    if (error = g.renderer.init(); !error) return fail(error.message);
  }
  std::vector<int> nodes;
  if (const int r = chosen_nodes(o, scene, nodes); r >= 0) return r;
  if (o.strain.temporal()) {  // the simulation's cost is its work: steps times vertices
    uint64_t vertices = 0;
    for (int node : nodes)
      for (const io::Primitive& p : scene.meshes[size_t(scene.nodes[size_t(node)].mesh)].primitives)
        vertices += p.vertex_count;
    if (!simulation_fits("weights", double(o.time), double(o.step), vertices)) return 2;
  }
  std::string csv = o.strain.measure == Measure::directional ? "node,primitive,vertex,weight_u,weight_v\n"
                                                             : "node,primitive,vertex,weight\n";
  std::vector<std::string> warnings = scene.warnings;
  for (int node : nodes)
    if (const int r = weigh_node(o, scene, animation, pose, node, pool, g, warnings, csv); r >= 0) return r;
  for (const std::string& w : warnings) std::fprintf(stderr, "wrinkles weights: warning: %s\n", w.c_str());
  return write_csv(o, csv);
}

}  // namespace wr::tools
