// Internal: a boundary loop closed by CGAL's minimum-weight polyline triangulation (Liepa),
// the fallback where ear cutting gets stuck on a twisted loop.
#pragma once

#include <vector>

#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"
#include "repair/boundary_loops.hpp"

namespace crust::detail {

class EdgeIndex;

inline constexpr FaceId kNoPatchFace = ~FaceId{0};

struct PolylinePatch {
  std::vector<Triangle> triangles;  // empty: no patch
  FaceId folded = kNoPatchFace;     // the mesh triangle the patch would fold onto most, if that was why
  std::size_t folded_edges = 0;     // loop edges where it would fold
};

/// The loop's n - 2 triangles, oriented like the mesh around it, or nothing when CGAL finds
/// none or the patch would break the mesh: a loop through a vertex twice, a new edge that
/// exists already (a third triangle on it), a loop edge that is no longer on the boundary
/// (`vt`: the rows of `triangles` before the added ones), or a triangle folded onto its neighbour across a
/// loop edge by more than `fold_limit` (radians; that neighbour is then `folded`).
PolylinePatch polyline_patch(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                     const VertexTriangles& vt, const EdgeIndex& edges, const TracedLoop& loop,
                                     double fold_limit);

}  // namespace crust::detail
