// Internal: the parts of FrameLayout that are derived rather than cooked (frame_layout.h).
#pragma once

#include <cstdint>
#include <span>

#include "frame_layout.h"

namespace wr::detail {

// Fills the derived parts of FrameLayout: the gather's windows (ell_window_base, ell_window_offset,
// windowed_block) from the ELL table, and the narrow blocks' 16-bit corners (block_vertex_base,
// corner_offset) from corner_vertex. build_topology and load_topology call it; it trusts a
// validated layout.
void derive_fast_paths(FrameLayout& layout);
// The compact precision's tables (ell_weight16, compact_inverse, compact_scale, compact_batch_begin)
// from the exact ones; derive_fast_paths calls it.
void derive_compact(FrameLayout& layout);

// CRC-32C of the bytes (the cooked topology's checksum; topology_io.cpp): by SSE 4.2's crc32
// instruction where the kernels' SIMD is on and the CPU has it, else by table (the same value).
uint32_t crc32c(std::span<const unsigned char> bytes);
uint32_t crc32c_portable(std::span<const unsigned char> bytes);

}  // namespace wr::detail
