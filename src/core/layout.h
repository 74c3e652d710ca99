// Internal: the parts of FrameLayout that are derived rather than cooked (topology.h).
#pragma once

#include "wrinkles/topology.h"

namespace wr::detail {

// Fills the derived parts of FrameLayout: the gather's windows (ell_window_base, ell_window_offset,
// windowed_block) from the ELL table, and the narrow blocks' 16-bit corners (block_vertex_base,
// corner_offset) from corner_vertex. build_topology and load_topology call it; it trusts a
// validated layout.
void derive_fast_paths(FrameLayout& layout);

}  // namespace wr::detail
