// Internal: reduced points that are not in the mesh joined back before the replay. A reduced
// point the extraction left out, or whose triangles the pinch, fan or boundary filters
// removed, is no vertex of the reduced mesh, so the replay never splits it and every original
// point under it would be missing. Each is joined into the mesh from the nearest vertex that
// is in it, as the replay joins a child to its sibling (VertexSplitter::split: inserted into
// the triangle or onto the boundary edge it falls in, then flips); from then on it splits
// like any other vertex. Nearest first, so that a region the filters emptied is grown back
// from its rim, each joined point a vertex for the next.
#pragma once

#include <cstdint>
#include <vector>

#include "replay/corner_mesh.hpp"
#include "replay/vertex_split.hpp"

namespace crust::replay {

struct RejoinResult {
  std::uint64_t joined = 0;      // nodes joined into the mesh
  std::uint64_t not_placed = 0;  // nodes with no mesh vertex within reach (their leaves stay missing)
};

/// Joins the merge graph nodes `missing` (not yet vertices of `m`, whose positions are those
/// of m.nodes) into the mesh. A node joins from the nearest vertex within `reach` (a length)
/// that has triangles; a node on the same point as that vertex, or with none within reach,
/// is not placed. Adds one vertex and two triangle slots per node (holes when unused).
RejoinResult rejoin(CornerMesh& m, const std::vector<CompactNodeId>& missing, double reach, SplitStats& stats);

}  // namespace crust::replay
