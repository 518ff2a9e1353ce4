// Parameters of the mesh output.
#pragma once

#include <cstddef>

namespace crust {

struct OutputParams {
  int draco_position_bits = 14;      // Draco position quantization (bits per coordinate)
  int draco_compression_level = 7;   // Draco compression level 0 (fastest) .. 10 (smallest)
  bool draco_normals = false;        // also store vertex normals in .drc output
  /// .ply: a vertex property `input_index` (uint, or double beyond 2^32 - 1) with the file
  /// index of the input point each vertex is, when known.
  bool input_index = true;
  /// .drc: write a 3D Tiles 1.1 tileset (directory named after the output without its
  /// extension) instead of one file; also done when one file would not fit the memory budget.
  bool tiles = false;
  std::size_t tile_max_faces = 1000000;  // triangles per tile at most
  /// .ply under mpirun with the replay over the ranks: every rank writes its own part of the
  /// file (MPI-IO; rank 0 writes all of it when a rank does not see the output directory).
  bool write_on_ranks = true;

};

}  // namespace crust
