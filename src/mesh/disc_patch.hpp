// Internal: the triangles around a hole, grown so that they stay a disc. Growing by whole
// vertex rings (grow_patch) stops being a disc as soon as the ring touches itself, another
// hole or a handle, which on noisy thin parts happens within one ring; here a triangle joins
// only when the hole's cone plus the patch stays a topological disc.
#pragma once

#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// For rings 1..`rings`: the triangles (sorted) reached within that many vertex rings of the
/// hole `loop` (a boundary loop of `triangles` as trace_loops gives it: the reverse of its
/// triangles' edges) that could join one by one, each across an edge of the patch's outer
/// boundary, keeping the hole's cone plus the patch a disc: a triangle joins with a new
/// vertex, or across two consecutive boundary edges (its middle vertex then inside, with its
/// whole star in the patch), and every outer edge is shared with a triangle outside. Empty
/// when the loop passes a vertex twice; fewer entries when a ring adds nothing.
std::vector<std::vector<FaceId>> disc_patches(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                                              const std::vector<PointId>& loop, int rings);

}  // namespace crust
