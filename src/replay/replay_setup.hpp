// Internal: what both replays (in memory, replay.cpp; streamed, streamed_replay.cpp) start
// from: the corner table of the reduced mesh, its vertices standing for their merge graph
// nodes, with the reduced points that are no vertex joined back into it (rejoin.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "io/mapped_file.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/rejoin.hpp"
#include "replay/vertex_split.hpp"

namespace crust::replay {

struct ReducedTable {
  CornerMesh m;  // positions: those of the nodes (m.nodes, the mapped nodes.bin)
  RejoinResult rejoined;
  SplitStats stats;  // of the joins
};

/// The reduced mesh's corner table over the mapped merge graph nodes `node_map`; the reduced
/// points that are no vertex (other than those in `left_out`) joined from their nearest
/// vertex. Throws crust::Error (resource) when a vertex has no node.
ReducedTable reduced_table(const Mesh& reduced, const DecimationResult& decimation, const io::MappedFile& node_map,
                           const std::vector<std::uint64_t>* left_out);

/// The original points under the reduced points `left_out` (their nodes' weights).
std::uint64_t leaves_under(const std::vector<std::uint64_t>* left_out, const DecimationResult& decimation,
                           const io::MappedFile& node_map);

/// The streamed replay's regions: runs of consecutive vertices of `m` (in Morton order) of at
/// most `points` original points each (node weights). Returns each region's first vertex and,
/// last, the vertex count; `region_of` gets each vertex's region.
std::vector<std::uint32_t> region_starts(const CornerMesh& m, std::uint64_t points, std::vector<std::uint32_t>& region_of);

}  // namespace crust::replay
