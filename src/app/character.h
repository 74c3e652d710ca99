// Everything needed to show a character with wrinkles, from a glTF file alone or from a rig file
// (docs/rig-format.md): the scene, the mesh instances, the decoded maps and masks, and the settings.
// The application layer (wrinkles_character, not installed): an application's way of putting io's
// pieces together, shared by the tool (`render`, `weights`, `composite --rig`, `rig init`), the viewer
// and the Python module. An engine builds its own from the installed io and core.
#pragma once

#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/io/png.h"
#include "wrinkles/io/rig.h"
#include "wrinkles/thread_pool.h"

namespace wr::io {

// One mesh node of the character as drawn (a character is usually several nodes).
struct CharacterPart {
  int node = -1;
  bool deformed = false;  // skinned or morphed: it gets dynamic wrinkles
  bool rigged = false;    // the rig's wrinkle maps, masks and region weights apply to it
  InstanceMesh mesh;
  int base = -1;  // its base normal map: index into Character::bases, or -1 (flat)
  float normal_scale = 1;
  float base_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};  // the base map's KHR_texture_transform (io::Material)
  bool has_material = false;                     // its material's base colour replaces the skin-like default
  float base_color[3] = {1, 1, 1};
  int color = -1;  // its base colour texture: index into Character::colors, or -1
  float color_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};  // the base colour texture's KHR_texture_transform
  // Its material's occlusion texture (index into Character::occlusions, or -1), strength, transform,
  // and the UV set it reads: the base colour texture's (true) or the maps' (false).
  int occlusion = -1;
  float occlusion_strength = 1;
  float occlusion_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
  bool occlusion_on_color_uv = true;
  // What the rig's maps, masks and layers (and a rig's base normal map) are read through: the
  // material's normal texture transform, else its base colour's (io::Material::map_uv).
  float map_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
};

struct Character {
  std::string path;  // what was loaded (.glb / .gltf / rig .json)
  bool has_rig = false;
  Rig rig;  // valid when has_rig
  Scene scene;
  std::vector<CharacterPart> parts;  // every mesh node of the scene with triangles (or the chosen ones)
  int node = -1;                     // the primary node: the rig's first node, else the first deformed one
                                     // (morph-driven region weights read its morph weights)
  std::vector<Image> bases;          // decoded base normal maps (the rig's, or the parts' material textures)
  std::vector<Image> colors;         // decoded base colour textures
  std::vector<Image> occlusions;     // decoded occlusion textures (the materials')
  std::vector<Image> maps;           // the rig's wrinkle maps, in rig order (none without a rig: flat)
  int stretch_map = -1, compress_map = -1;  // the maps the dynamic weights drive (two_maps below), or -1
  // The directional measure's roles: the maps named compress_u, compress_v, stretch_u, stretch_v, or -1
  // (the renderer then falls back to the compress or stretch map)
  int directional_maps[4] = {-1, -1, -1, -1};
  std::vector<Image> masks;  // region masks, four regions each
  // The colour (albedo) and occlusion layers: the rig's base_color / base_occlusion and
  // each map's variant (an empty image where a map has none; empty vectors without a base layer).
  Image base_color, base_occlusion;
  std::vector<Image> color_variants, occlusion_variants;
  CaptureTake take;  // the rig's capture take, or empty
  // Settings (from the rig, else the documented defaults).
  Smoothing smoothing = Smoothing::angle;
  float gain_stretch = 1, gain_compress = 1, weld_epsilon = 0;
  bool dynamic = true;
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  BiasSource bias = BiasSource::attribute;  // the rig's dynamic.bias
  StrainOptions strain;                     // the rig's dynamic.measure, iterations, power, temporal
  bool generic_maps = false;                // maps are add_generic_maps', not a rig's
};

// Loads FILE.glb / FILE.gltf or a rig file (a path ending in .json). Every mesh node of the default
// scene that has triangles becomes a part, in node order: deformed ones get dynamic wrinkles, static
// ones are drawn unwrinkled so the character looks whole; a rig's maps, masks and layers apply to its
// mesh.node(s) (every deformed node when it names none). `nodes` (names or indices, from --node)
// keeps only those nodes. Base normal maps: the rig's base_normal_map for its nodes, else each part's
// material normal texture (PNG or JPEG). Every wrinkle map, mask and layer of the rig is decoded.
// Returns ok or a code and one line "FILE: cause" (status.h). Repairs and things left out (an
// unreadable texture, more maps or regions than the renderer shades, variants without a base layer)
// are added to `warnings`.
Status load_character(const std::string& path, Character& out, std::vector<std::string>& warnings,
                      const std::vector<std::string>& nodes = {});

// Wrinkles out of the box for a character without a rig: built-in tiling stretch and compress maps
// (procedural_maps.h) that the dynamic weights drive, each deformed part reading them through its map
// UVs scaled so that a tile spans about an 8th of the part's rest size on the surface (the scale
// comes from the part's own UV density: sqrt(UV area / surface area)). Parts without UVs or without
// area keep flat maps. Does nothing to a character with a rig (its maps are the artist's); sets
// `generic_maps` when it added them.
void add_generic_maps(Character& character, uint32_t size = 256);

// Rebuilds every part's InstanceMesh with another bias source (the viewer's setting).
void rebuild_parts(Character& character, BiasSource bias, std::vector<std::string>& warnings);

// The node named or numbered `name` among the scene's mesh nodes ("" = the first deformed instance,
// else the first mesh node); -1 if none.
int find_mesh_node(const Scene& scene, const std::string& name);

// The scene's mesh nodes for a message: "\"Body\", \"Head\", 7" (names, or indices where unnamed), or "none".
std::string mesh_node_names(const Scene& scene);

// The maps the dynamic weights drive, by role: the maps named "stretch" / "compress" (always so in
// the signed form), else a general-form rig's first two; -1 where there is none.
void two_maps(const Rig& rig, int& stretch, int& compress);

// What the renderer shades at most (the GPU's WR_MAX_MAPS and WR_MAX_REGIONS): more maps or regions
// load with a warning, and `composite --rig` bakes them all.
inline constexpr size_t kShadedMaps = 8, kShadedRegions = 40;

// What a rig's images (maps, masks, layers, base map) may decode to in all, each use of a file
// counted (a file named many times is decoded once and copied).
inline constexpr uint64_t kMaxRigImageBytes = uint64_t(4) << 30;

// Every map's weight per mask slot at `time`, slot-major: out[slot * K + k] with
// K = rig.maps.size() and slot = 4 * mask + channel; regions sharing a slot add (clamped to 1). There
// are 4 slots per mask, or one when the rig has a single region and no mask (it covers everything).
// This is what the bake (CompositeDesc::map_weights) and the renderer take. Morph-driven weights read
// the pose's morph weights of the character's primary node, capture-driven ones its take. The rig's
// top_k applies unless `top_k` >= 0 overrides it (0 = every region). Empty without a rig.
std::vector<float> slot_weights(const Character& character, const Pose& pose, float time, int top_k = -1);

// The character's pose at `time`: evaluate_pose() of `animation`, then the rig's capture take (when
// it has one) drives the morph targets it names: on every part, a target whose name is one of
// ARKit's 52 blendshapes (in any case) that the take has a column for takes the take's value at
// `time` instead of the animation's, so the take moves the face and the dynamic wrinkles follow.
void character_pose(const Character& character, int animation, float time, Pose& pose);

// What the rig's morph- and capture-driven weights read at `pose`: the primary node's morph targets
// and the character's capture take.
SourceInputs source_inputs(const Character& character, const Pose& pose);

// What a rig's bakes read, prepared once (prepare_bake): the base normal map and the masks as RGBA
// (channels a mask lacks read 0, as on the GPU).
struct RigBake {
  const Image* base = nullptr;  // into the character's bases
  std::vector<Image> masks;
};

// Ok, or a code and "RIG: cause": no rig, no base normal map (neither the rig's base_normal_map nor a
// normal texture on the primary node's material), or a one-channel base.
Status prepare_bake(const Character& character, RigBake& out);

// The rig's normal map at `time`, as `wrinkles composite --rig` bakes it: the rig's maps, masks and
// region weights at `time` (slot_weights, with `top_k` as there) composited onto the base with the
// rig's blend and green convention. `out` gets the base's size, 4 channels where the base has 4 (its
// alpha copied), else 3, and `bits` bits (0 = the base's). `map_weights`, when given, receives the
// slot weights used (what the colour and occlusion layers take). Ok, or a code and "RIG: cause".
Status bake_rig(const Character& character, const RigBake& bake, float time, Image& out, int top_k = -1,
                unsigned bits = 0, ThreadPool* pool = nullptr, std::vector<float>* map_weights = nullptr);

// The times an offline evaluation at `time` visits: with temporal smoothing, 0, step, 2 step, ... and
// `time` last (that step possibly shorter), so a result never depends on how the time was reached;
// without it, `time` alone.
std::vector<float> simulation_times(float time, float step, bool temporal);

// The same grid continued from an earlier time: the multiples g_k = float(k * step) (computed in
// double) with after < g_k < time, then `time`. Frames stepped in turn, simulation_steps(previous
// frame, frame, step), visit the grid of the whole run and each frame's time: for a frame on the grid,
// the same times simulation_times gives it. `after` < 0 starts at 0.
std::vector<float> simulation_steps(float after, float time, float step);

}  // namespace wr::io
