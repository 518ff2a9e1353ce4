// Internal: the streamed replay's state between two regions (streamed_replay.cpp), as a
// checkpoint writes it to a file and a resumed replay reads it back: the part of the
// full-resolution mesh still in memory, its maps to the reduced mesh, the counters, and how
// far the staged files had come. A replay continued from it writes the same bytes as one
// that was never stopped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "crust/io/staged_mesh.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/vertex_split.hpp"

namespace crust::replay {

struct StreamedState {
  std::uint32_t regions_done = 0;
  CornerMesh w;                                        // in memory (w.nodes: the mapped nodes, not saved)
  std::vector<std::uint32_t> owner, frontier, out_id;  // per vertex in memory
  std::vector<std::uint32_t> w_of_v0, w_of_t0;         // reduced vertex, triangle -> in memory
  std::vector<std::uint8_t> loaded;                    // per reduced triangle
  SplitStats cell_stats, splitter_stats;               // of the parallel cells; of the sequential splitter
  std::uint64_t walled = 0, retried = 0, folds = 0, leaf_vertices = 0, peak_vertices = 0, peak_triangles = 0,
                peak_bytes = 0;
  StagedMesh staged;  // the staged files so far: counts, bounds, wide index (not the paths)
};

/// Writes `s` to `path` (through a temporary beside it, renamed). Throws crust::Error
/// (resource) naming the file when a write fails.
void save_streamed_state(const std::filesystem::path& path, const StreamedState& s);

/// Reads `path` into `s` (keeping s.w.nodes), checked to belong to a reduced mesh of
/// `reduced_vertices` and `reduced_triangles`. Throws crust::Error (input) naming the file.
void load_streamed_state(const std::filesystem::path& path, StreamedState& s, std::size_t reduced_vertices,
                         std::size_t reduced_triangles);

}  // namespace crust::replay
