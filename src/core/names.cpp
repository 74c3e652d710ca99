// Names of the enums as the command line and the rig file spell them.
#include <cstring>

#include "wrinkles/blend.h"
#include "wrinkles/curves.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/topology.h"

namespace wr {
namespace {

template <class E, size_t N>
bool parse_name(const char* name, E& out, const E (&values)[N]) {
  for (E v : values)
    if (name && !std::strcmp(name, to_string(v))) return out = v, true;
  return false;
}

}  // namespace

const char* to_string(Blend blend) {
  switch (blend) {
    case Blend::whiteout: return "whiteout";
    case Blend::rnm: return "rnm";
    case Blend::udn: return "udn";
    case Blend::partial_derivative: return "partial-derivative";
    case Blend::linear: return "linear";
  }
  return "?";
}
bool parse_blend(const char* name, Blend& out) {
  return parse_name(name, out, kAllBlends);
}

const char* to_string(Smoothing mode) {
  switch (mode) {
    case Smoothing::angle: return "angle";
    case Smoothing::uniform: return "uniform";
    case Smoothing::none: return "none";
    case Smoothing::vertex_index: return "vertex-index";
  }
  return "?";
}

bool parse_smoothing(const char* name, Smoothing& out) {
  return parse_name(name, out, kAllSmoothings);
}

const char* to_string(Green green) { return green == Green::directx ? "directx" : "opengl"; }
bool parse_green(const char* name, Green& out) { return parse_name(name, out, kAllGreens); }

const char* to_string(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::step: return "step";
    case Interpolation::linear: return "linear";
    case Interpolation::cubic: return "cubic";
  }
  return "?";
}
bool parse_interpolation(const char* name, Interpolation& out) {
  return parse_name(name, out, kAllInterpolations);
}

}  // namespace wr
