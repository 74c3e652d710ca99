// The wrinkle rig file (docs/rig-format.md): which mesh, which maps, which regions, where each
// region's weight comes from, and the dynamic-wrinkle settings. JSON, validated on load with the JSON
// path of every problem, e.g. `regions[3].channel: "x" is not one of r, g, b, a`.
#pragma once

#include <string>
#include <vector>

#include "wrinkles/blend.h"
#include "wrinkles/curves.h"
#include "wrinkles/io/capture.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/strain.h"
#include "wrinkles/topology.h"

namespace wr::io {

// One weight source: a constant, a keyframed curve, a sum of coefficients times glTF morph-target
// weights, or a sum of coefficients times a capture take's ARKit blendshapes.
struct WeightSource {
  enum class Kind : uint8_t { constant, curve, morph, capture } kind = Kind::constant;
  float value = 0.0f;
  Channel curve;
  std::vector<std::string> morph_names;   // morph: a name, or a decimal index as text; capture: ARKit names
  std::vector<float> morph_coefficients;  // one per name
};

struct Region {
  std::string name;
  uint32_t mask = 0, channel = 0;         // region = masks[mask], channel (0 = r .. 3 = a)
  WeightSource weight;                    // the talk's signed slider (two-map rigs)
  std::vector<WeightSource> map_weights;  // general form: one unsigned weight per map (K-map rigs)
};

struct WrinkleMap {
  std::string name, file;  // file as written in the rig, resolved against the rig's folder in `path`
  std::string path;
  // The map's colour (albedo) and occlusion variants, blended with its influence (composite.h,
  // LayerDesc); "" = none. As written, and resolved.
  std::string color, color_path, occlusion, occlusion_path;
};

struct Rig {
  std::string file;                  // the rig file itself
  std::string mesh_file, mesh_path;  // the glTF (as written, and resolved)
  std::vector<std::string> nodes;    // the nodes the maps and masks apply to: names or indices as text
                                     // (mesh.node or mesh.nodes; empty = every deformed node)
  std::string base_normal_map, base_normal_map_path;  // "" = the material's normal texture
  std::string base_color, base_color_path;            // the base colour layer, or "" (none)
  std::string base_occlusion, base_occlusion_path;    // the base occlusion layer, or "" (none)
  bool signed_form = true;  // true: maps = {stretch, compress}, regions carry `weight`
  std::vector<WrinkleMap> maps;
  std::vector<std::string> masks, mask_paths;
  std::vector<Region> regions;
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  uint32_t top_k = 0;  // animated wrinkles: only the top_k regions of largest |weight| count (0 = all)
  struct Capture {
    std::string file, path;  // as written, and resolved; "" = no take
    float fps = 30.0f;       // the take's frame rate (its timecodes' frames)
  } capture;
  struct Dynamic {
    bool enabled = true;
    Smoothing smoothing = Smoothing::angle;
    float gain_stretch = 1.0f, gain_compress = 1.0f, weld_epsilon = 0.0f;
    BiasSource bias = BiasSource::attribute;  // "attribute" (_WRINKLE_BIAS), "none", or "color.r|g|b|a"
    StrainOptions strain = {};  // beyond the talk: measure, iterations, power, temporal (attack, release)
  } dynamic;
};

// Reads and validates a rig file. Returns ok or a code and one line "FILE: json.path: problem"
// (invalid_data; file_not_found where a referenced file is missing, data_too_short when empty); referenced files
// must exist (they are not decoded here).
Status load_rig(const std::string& path, Rig& rig);

// The same from the file's text; `name` is what messages call it, files resolve against base_dir.
Status load_rig_text(const std::string& text, const std::string& name, const std::string& base_dir, Rig& rig);

// The rig as rig-file JSON (docs/rig-format.md), with the paths as they were written; empty when one
// of its strings (a file name, say) is not UTF-8, which JSON cannot hold. load_rig_text
// of the result gives the same rig back.
std::string rig_text(const Rig& rig);

// Writes rig_text(rig) to `path` atomically; an existing file is first kept as "PATH.bak" (replacing
// an older backup). Returns ok or Result::io_error and "PATH: cause".
Status save_rig(const Rig& rig, const std::string& path);

// Sets the value at `time` in a weight source: a curve gets a key there, or the nearest key within
// `snap` seconds takes the value and keeps its time (the viewer passes half a frame, so keying twice
// near one time never makes near-duplicate keys); a constant becomes a curve holding its old value
// at time 0 and the new key, a morph- or capture-driven weight a curve from 0 at time 0 (the drive is
// replaced), with linear interpolation. Values are clamped to [lo, 1].
void set_key(WeightSource& source, float time, float value, float lo = -1.0f, float snap = 0.0f);

// The last key time over every curve of the rig (0 when it has none): where its animation ends.
float last_key_time(const Rig& rig);

// What morph- and capture-driven weights read at a time: the primary node's morph target names and
// weights, and the rig's capture take (null when it has none).
struct SourceInputs {
  const std::vector<std::string>* morph_names = nullptr;
  const std::vector<float>* morph_weights = nullptr;
  const CaptureTake* take = nullptr;
};

// Evaluates a weight source at `time`. Curves and constants are clamped to [-1, 1]; morph- and
// capture-driven sums too.
float evaluate(const WeightSource& source, float time, const SourceInputs& inputs);

// Every region's weight per map at `time`, R x K row-major, in [0, 1]: the signed
// form gives (a_stretch, a_compress) = (max(-s, 0), max(s, 0)) in the order of rig.maps; the general
// form its sources clamped to [0, 1]. With top_k > 0 only the top_k regions of largest
// |weight| keep theirs (a K-map region ranks by its largest per-map weight; ties: lower region index
// first); the others weigh 0.
std::vector<float> map_weights_at(const Rig& rig, float time, const SourceInputs& inputs, uint32_t top_k);

}  // namespace wr::io
