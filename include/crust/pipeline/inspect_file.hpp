// crust inspect of a file: in memory when the mesh fits the memory budget (inspect_mesh),
// else streamed (StreamedInspector over stream_mesh_triangles: a binary PLY or a tileset of
// any size), with the same figures.
#pragma once

#include <cstdint>
#include <filesystem>

#include "crust/mesh/inspect.hpp"

namespace crust {

struct InspectFileOptions {
  std::filesystem::path reference;  // a mesh with faces, or points
  std::filesystem::path points;     // the input points: the fraction that are vertices
  std::size_t samples = InspectOptions{}.samples;
  unsigned seed = 0;
  std::uint64_t memory_budget = 0;  // 0: as grid.memory_budget's default
  enum class Mode { automatic, in_memory, streamed };
  Mode mode = Mode::automatic;      // automatic: streamed when the mesh would not fit the budget
};

/// Throws crust::Error naming the files.
Inspection inspect_file(const std::filesystem::path& mesh, const InspectFileOptions& options);

}  // namespace crust
