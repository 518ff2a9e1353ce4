// Internal: the quantization grid of a staged mesh's tileset (staged_grid.cpp), chosen
// without holding the mesh: no two vertices may share a grid point, or the tiles' decoded
// vertices would weld them into degenerate, non-manifold triangles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <unordered_map>

#include "crust/io/staged_mesh.hpp"

namespace crust::io {

struct StagedGrid {
  int bits = 0;
  double step = 0;
  /// Vertices moved to a free grid point next to the one they shared (by at most
  /// sqrt(3) steps): those of the closest pairs, which no grid the tiles allow separates.
  std::unordered_map<std::uint32_t, Vec3> moved;
  std::uint64_t unseparated = 0;  // vertices still sharing a grid point (no free neighbour)
};

/// The grid for `vertices` (the staged mesh's): `bits` when every vertex has a grid point of
/// its own there, else 22 (the most tile_grid_step allows), with the
/// vertices that still share a point moved to free neighbouring points. An external sort of
/// the grid points (within `memory` bytes, its runs in `scratch`) per candidate.
StagedGrid staged_grid(const StagedVertex* vertices, const StagedMesh& staged, int bits,
                       const std::filesystem::path& scratch, std::size_t memory);

}  // namespace crust::io
