// Internal: how many bits of position quantization a mesh needs so that no two of its distinct
// vertex positions share a quantized position (position_bits.cpp).
#pragma once

#include <string>

#include "crust/util/types.hpp"

namespace crust::io {

/// The smallest number of bits >= `bits` (at most 30, Draco's limit) at which quantizing the
/// mesh's vertices on a grid of (2^bits - 1) steps over the bounding box's largest side, as
/// Draco does, keeps every distinct position distinct: a dense scan at 14 bits otherwise
/// makes degenerate triangles (the bunny's merged range scans: 78 vertices, 156 triangles).
/// Logs when it raises `bits`, naming `file`.
int collision_free_position_bits(const Mesh& mesh, int bits, const std::string& file);

}  // namespace crust::io
