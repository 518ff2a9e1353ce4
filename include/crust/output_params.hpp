// Parameters of the mesh output.
#pragma once

namespace crust {

struct OutputParams {
  int draco_position_bits = 14;      // Draco position quantization (bits per coordinate)
  int draco_compression_level = 7;   // Draco compression level 0 (fastest) .. 10 (smallest)
  bool draco_normals = false;        // also store vertex normals in .drc output
};

}  // namespace crust
