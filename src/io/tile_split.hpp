// The split of a mesh into the tiles of a tiled output (tile_split.cpp): spatial regions of
// at most a given number of triangles, each with its vertices on the tileset's shared
// quantization grid.
#pragma once

#include <cstddef>
#include <vector>

#include "io/readers.hpp"

namespace crust::io {

/// The finest grid the tiles take: 22 bits over the extent, rounded down to a power of two,
/// span fewer than 2^23 steps, the range in which Draco's float quantization (x + 0.5,
/// floored, in float32) is exact. At 23 bits a tile could span up to 2^24 steps, and grid
/// values from 2^23 on, where a float's spacing is 1, were rounded to the wrong step: 8.6% of
/// the vertices of a tile spanning the whole mesh moved by a step, and tiles no longer
/// shared their seam vertices.
inline constexpr int kMaxTileGridBits = 22;

/// The grid every tile's vertices are snapped to: spacing a power of two, at most the
/// spacing `bits` bits give over the mesh's largest extent (and at least 2^-kMaxTileGridBits
/// of it, rounded down); grid points are multiples of the spacing in the input's
/// coordinates, so a tile centre plus a tile coordinate is exact in double.
double tile_grid_step(const Mesh& mesh, int bits);
double tile_grid_step(const Bounds& bounds, int bits);  // the same over given bounds

/// Triangle ids per tile: split at the median triangle centre along the longest axis of the
/// centres, recursively, until each part has at most `max_faces` triangles; tiles in the
/// order of the splits (neighbours in space are near in the list).
std::vector<std::vector<FaceId>> split_into_tiles(const Mesh& mesh, std::size_t max_faces);

/// The tile of `faces`: its vertices (those the triangles use, in increasing id order) on the
/// grid of `step`, counted from the lowest grid point of their bounds.
GridTile make_grid_tile(const Mesh& mesh, const std::vector<FaceId>& faces, double step);

}  // namespace crust::io
