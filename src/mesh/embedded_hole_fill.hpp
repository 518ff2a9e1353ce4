// Internal: filling holes in a plane embedding of the patch around them. Where the surface
// around a small hole is crumpled (noise on a thin part), neither ear cutting in space nor a
// projection onto a plane finds a valid patch; a convex-combination embedding of the patch
// (Tutte 1963, Floater 1997) always exists for a disc: the outer loop on a circle by arc
// length, every other vertex at the mean of its neighbours, each hole coned to a virtual
// centre. In that embedding every hole is a simple polygon, and a triangulation of it can
// neither overlap the patch nor repeat one of its edges.
#pragma once

#include <optional>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// The triangles that close every hole of the mesh inside `patch` (sorted indices into
/// `triangles`, a consistently oriented mesh with vertex rows `vt`), oriented like the patch;
/// nothing when the patch is not a disc bounded by one simple loop, a hole loop touches
/// itself, or the embedding comes out folded in floating point. The patch's own triangles
/// are not changed.
std::optional<std::vector<Triangle>> fill_holes_in_embedding(const std::vector<Vec3>& points,
                                                             const std::vector<Triangle>& triangles,
                                                             const VertexTriangles& vt,
                                                             const std::vector<FaceId>& patch);

}  // namespace crust
