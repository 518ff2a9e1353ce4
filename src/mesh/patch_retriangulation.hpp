// Internal: re-triangulating a patch of a mesh in a plane. Where vertices moved (translation
// back, thesis 7.2.2) or a hole sits where ear cutting cannot close it (a sharp corner), the
// triangles around are replaced by the constrained Delaunay triangulation (CGAL, exact
// predicates) of the patch's vertices projected onto a plane, bounded by the patch's outer
// loop: a triangulation with every vertex kept and every triangle facing the plane's normal.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"

namespace crust {

/// The triangles with a vertex among `vertices`, sorted.
std::vector<FaceId> triangles_at(const VertexTriangles& vt, std::vector<PointId> vertices);
/// The patch and every triangle sharing a vertex with it (one vertex ring more), sorted.
std::vector<FaceId> grow_patch(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                               const std::vector<FaceId>& patch);
/// The triangles within `rings` vertex rings of triangle t (rings = 1: those sharing a vertex
/// with t), sorted.
std::vector<FaceId> triangles_around(const std::vector<Triangle>& triangles, const VertexTriangles& vt, FaceId t,
                                     int rings);

/// A patch's outer loop (in order: the patch lies on its left), its inner vertices (sorted;
/// their stars lie in the patch) and the loop's successor map.
struct PatchOutline {
  std::vector<PointId> loop;
  std::vector<PointId> inner;
  std::unordered_map<PointId, PointId> outer_next;
};
/// Nothing when the patch is not a disc bounded by one loop that touches itself nowhere (holes
/// of the mesh inside it are allowed).
std::optional<PatchOutline> patch_outline(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                                          const std::vector<FaceId>& patch);

/// 1 when a, b, c turn counter-clockwise, -1 clockwise, 0 on a line (exact predicate).
int orientation(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c);

/// The new triangles of `patch` (indices into `triangles`, a consistently oriented mesh with
/// its vertex rows `vt`), or nothing when the patch cannot be re-triangulated in the plane
/// with normal `normal`: its boundary (the edges shared with the rest of the mesh) must be
/// one loop that projects onto a simple polygon turning counter-clockwise about the normal,
/// with every other patch vertex inside and no two vertices on one point. Holes of the mesh
/// inside the patch are filled. Every vertex inside the loop has all its triangles in the
/// patch, and no new edge exists in the mesh outside the patch, so the result replaces the
/// patch without a non-manifold edge.
std::optional<std::vector<Triangle>> retriangulate_patch(const std::vector<Vec3>& points,
                                                         const std::vector<Triangle>& triangles,
                                                         const VertexTriangles& vt, const std::vector<FaceId>& patch,
                                                         const Vec3& normal);

/// Replaces folded triangles by re-triangulated patches around them (1 to 3 rings), in the
/// plane of the summed `plane_normals` of the patch's vertices (e.g. of the surface before
/// the vertices moved; null: the patch's area-weighted normal). Returns the fold-overs left.
std::size_t unfold_by_patches(const std::vector<Vec3>& points, std::vector<Triangle>& triangles,
                              const std::vector<Vec3>* plane_normals);

}  // namespace crust
