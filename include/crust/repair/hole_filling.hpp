// Hole tracing and filling (thesis 9.3, Figs. 9.13-9.19): boundary loops are traced along
// boundary edges (at a vertex with more than two boundary edges the next edge is chosen
// with the half-space rule of Fig. 9.17) and holes of up to max_hole_edges edges are
// closed by 3D ear cutting.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/repair/repair_params.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// One traced boundary loop: its vertices in order, such that the loop runs along the
/// boundary edges in the direction opposite to the triangles' own (so that triangles added
/// with the loop's order keep the mesh's orientation).
struct BoundaryLoop {
  std::vector<PointId> vertices;
};

/// Traces every boundary loop of an edge-manifold, consistently oriented triangle set.
/// `normals` are unit point normals (sign irrelevant), used by the half-space rule.
std::vector<BoundaryLoop> trace_boundary_loops(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                               const std::vector<Triangle>& triangles);

struct HoleFillingStats {
  std::size_t holes = 0;             // boundary loops found
  std::size_t filled = 0;            // closed completely
  std::size_t partly_filled = 0;     // not closed: no valid ear remained (maybe none was added)
  std::size_t left_open = 0;         // larger than max_hole_edges (boundaries: shape improvement only)
  std::size_t triangles_added = 0;
  std::size_t patch_filled = 0;      // of the filled: closed by re-triangulating the patch around
  std::size_t embedding_filled = 0;  // of those: closed in a plane embedding of a crumpled patch
  std::size_t gaps_filled = 0;       // of the filled: sampling gaps beyond max_hole_edges
  std::size_t gaps_unsupported = 0;  // gap candidates ear cutting did not close over the points
  std::size_t polyline_filled = 0;   // loops still open after ear cutting, closed by a polyline patch
  std::size_t triangles_peeled = 0;  // crumpled triangles removed so that a patch fits (see peel_and_patch)
  std::size_t fan_closed = 0;        // of the filled: closed in the last pass, the few vertices left without a valid ear by a fan
};

/// Fills holes of up to params.max_hole_edges edges in place (counted both as edges and as
/// perimeter over the local edge length, so that a rim of a few long edges stays open); the result has no
/// non-manifold edge and keeps a consistent orientation. Larger loops are boundaries and
/// only get the shape improvement of 9.3 (ears with the stricter angle limit).
HoleFillingStats fill_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                            std::vector<Triangle>& triangles, const RepairParams& params);

/// Fills only the holes of up to `max_edges` edges (by edge count alone) and leaves every
/// other loop as it is (the triangle holes after fan filtering, 9.1).
HoleFillingStats fill_small_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                  std::vector<Triangle>& triangles, std::size_t max_edges);

}  // namespace crust
