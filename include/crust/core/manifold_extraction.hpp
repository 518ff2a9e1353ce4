// Manifold extraction (thesis 8.6, Fig. 8.10): grows a consistently oriented 2-manifold
// through the primary surface with a priority queue (flattest continuation first),
// choosing among several triangles on one edge with the shortest-edge rule (or the
// smallest-angle or first-tetrahedron rules), restarting until every point was tried.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/core/crust_params.hpp"
#include "crust/util/progress.hpp"
#include "crust/core/delaunay.hpp"
#include "crust/core/voronoi_filter.hpp"

namespace crust {

/// The primary surface: marked Delaunay faces, each with the cell it was taken from and the
/// local index of the opposite vertex in that cell (for the first-tetrahedron rule).
struct PrimarySurface {
  std::vector<Triangle> triangles;
  std::vector<CellId> cell;
  std::vector<std::uint8_t> opposite;  // local vertex index in `cell` opposite the face
};
PrimarySurface primary_surface(const Tetrahedra& tets, const FaceMarks& marks);

struct ExtractionStats {
  std::size_t start_triangles = 0;     // growth restarts (one per region)
  std::size_t deferred_retries = 0;    // edges retried after the queue ran dry
  std::size_t pinches = 0;             // continuations allowed to touch a used point's other fan
  std::size_t pinched_triangles_removed = 0;  // fans dropped at vertices left pinched
  std::size_t unused_points = 0;       // points on no extracted triangle
  std::size_t flipped_components = 0;  // closed components turned outwards
};

/// Extracts oriented triangles (point ids) from the primary surface.
/// `tets` is used only by the first-tetrahedron rule.
std::vector<Triangle> extract_manifold(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                       const PrimarySurface& surface, const Tetrahedra& tets,
                                       const CrustParams& params, ExtractionStats* stats = nullptr,
                                       Progress* progress = nullptr);

}  // namespace crust
