// The application layer (not installed): an io::Character on the GPU: each part's mesh with its topology, the maps and masks as textures,
// and the per-frame steps (pose, weights, material with the region weights at a time, drawing every
// part where it stands).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mesh_data.h"
#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/renderer.h"
#include "character.h"

namespace wr::gl {

struct CharacterGpu {
  struct Part {
    Topology topology;
    MeshData data;
    GpuMesh mesh;
    io::Mat4 display = io::identity4();  // where set_pose's pose puts this part (display_transform)
  };
  std::vector<std::unique_ptr<Part>> parts;  // one per character part, in the same order (GpuMesh is
                                             // not movable)
  std::vector<Texture> bases;                // one per character base map
  std::vector<Texture> colors;               // one per character base colour texture
  std::vector<Texture> occlusions;           // one per character occlusion texture
  Texture maps;                              // the rig's wrinkle maps (array; the first WR_MAX_MAPS), or none
  Texture masks;                             // its masks (array; the first WR_MAX_MASKS), or none
  Texture color_layers, occlusion_layers;    // base + variants (array), or none
  uint32_t color_variants = 0, occlusion_variants = 0;  // bit k: map k has a variant
  Timings timings;  // the last update_weights and draw, summed over the parts (when the renderer times)

  // Builds each part's topology with `smoothing` (the character's own unless overridden) and uploads.
  // Returns ok or a code and "FILE: cause" (status.h).
  Status upload(const io::Character& character, Smoothing smoothing);
  // What the beyond-the-talk edge or directional measure reads on the compute path, for every deformed part
  // (upload does it for the character's measure; the viewer when its setting changes). Directional
  // needs TEXCOORD_0: a part without is an error naming it.
  Status ensure_strain(const io::Character& character, Measure measure);
  // Uploads the rig's maps, masks and layers again (after the character's images changed).
  Status upload_rig_textures(const io::Character& character);
  // The pose of this frame for every part (joint matrices, root scale, morph weights, display).
  void set_pose(const io::Character& character, const io::Pose& pose);
  // Deforms every part and computes the dynamic weights of the deformed ones.
  Status update_weights(Renderer& renderer, const WeightSettings& settings);  // every part; the first refusal
  // The material at `time`: the wrinkle maps, masks, layers and the rig's weights of every region and
  // map (io::slot_weights; top_k >= 0 overrides the rig's), and the dynamic weight's two maps (the
  // base map and the per-part switches are set by draw()).
  Material material(const io::Character& character, const io::Pose& pose, float time, int top_k = -1) const;
  // Draws every part at the last set_pose into `target` (cleared first when desc.clear): each part
  // with its own base map, colour and display transform; animated wrinkles on the rig's parts only,
  // dynamic ones on deformed parts only.
  void draw(Renderer& renderer, const io::Character& character, const Material& material,
            const DrawDesc& desc, RenderTarget& target);
};

// Where a part's deformed mesh is shown: its positions are relative to its own anchor (and, when
// skinned, scale-normalised), so io::skinning_pose's `display` puts them back where it stands.
io::Mat4 display_transform(const io::Character& character, const io::CharacterPart& part,
                           const io::Pose& pose);

// Grows [lo, hi] by every part's deformed mesh at `pose`, where display_transform puts it (start from
// lo = +huge, hi = -huge).
void expand_bounds(const io::Character& character, const io::Pose& pose, float lo[3], float hi[3]);

}  // namespace wr::gl
