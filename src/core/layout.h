// Internal: the parts of FrameLayout that are derived rather than cooked (topology.h).
#pragma once

#include "wrinkles/topology.h"

namespace wr::detail {

// Fills ell_window_base, ell_window_offset and windowed_block from the ELL table (FrameLayout).
// build_topology and load_topology call it; it trusts a validated layout.
void derive_windows(FrameLayout& layout);

}  // namespace wr::detail
