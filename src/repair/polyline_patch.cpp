// A hole closed by CGAL::Polygon_mesh_processing::triangulate_hole_polyline, checked against
// the mesh it goes into. The only CGAL translation unit of the repair.
#include "repair/polyline_patch.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/utility.h>

#include <algorithm>
#include <iterator>
#include <unordered_map>
#include <unordered_set>

#include "repair/ear_cutting.hpp"
#include "repair/ear_evaluation.hpp"

namespace crust::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

std::uint64_t directed(PointId a, PointId b) { return (std::uint64_t{a} << 32) | b; }

bool has_repeated_vertex(std::vector<PointId> vertices) {
  std::sort(vertices.begin(), vertices.end());
  return std::adjacent_find(vertices.begin(), vertices.end()) != vertices.end();
}

// The one triangle with the directed edge a -> b when no other triangle has the edge
// (the loop edge is still on the boundary), kNoPatchFace otherwise.
FaceId only_triangle_on(const std::vector<Triangle>& triangles, const VertexTriangles& vt, PointId a, PointId b) {
  FaceId found = kNoPatchFace;
  int count = 0;
  for (const FaceId f : vt.of(a)) {
    const Triangle& t = triangles[f];
    for (int k = 0; k < 3; ++k) {
      if (t[k] == a && t[(k + 1) % 3] == b) found = f, ++count;
      if (t[k] == b && t[(k + 1) % 3] == a) count += 2;
    }
  }
  return count == 1 ? found : kNoPatchFace;
}

}  // namespace

PolylinePatch polyline_patch(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                     const VertexTriangles& vt, const EdgeIndex& edges, const TracedLoop& loop,
                                     double fold_limit) {
  const std::vector<PointId>& v = loop.vertices;
  const std::size_t n = v.size();
  if (n < 3 || has_repeated_vertex(v)) return {};
  std::vector<Kernel::Point_3> polyline;
  polyline.reserve(n);
  for (const PointId p : v) polyline.emplace_back(points[p].x, points[p].y, points[p].z);
  std::vector<CGAL::Triple<int, int, int>> found;
  CGAL::Polygon_mesh_processing::triangulate_hole_polyline(polyline, std::back_inserter(found));
  if (found.size() != n - 2) return {};

  std::vector<Triangle> patch;
  patch.reserve(found.size());
  for (const auto& t : found)
    patch.push_back({v[static_cast<std::size_t>(t.first)], v[static_cast<std::size_t>(t.second)],
                     v[static_cast<std::size_t>(t.third)]});
  // Orientation: loop edge 0 (v0 -> v1) must appear in that direction, as in the ear cutting.
  const auto has_directed = [](const Triangle& t, PointId a, PointId b) {
    return (t[0] == a && t[1] == b) || (t[1] == a && t[2] == b) || (t[2] == a && t[0] == b);
  };
  if (std::none_of(patch.begin(), patch.end(), [&](const Triangle& t) { return has_directed(t, v[0], v[1]); }))
    for (Triangle& t : patch) std::swap(t[1], t[2]);
  std::unordered_map<std::uint64_t, std::size_t> by_edge;
  for (std::size_t i = 0; i < patch.size(); ++i)
    for (int k = 0; k < 3; ++k) by_edge.emplace(directed(patch[i][k], patch[i][(k + 1) % 3]), i);
  // Every loop edge once in the loop's direction, against a neighbour it does not fold onto.
  PolylinePatch folds;
  double worst = 0;
  std::unordered_set<std::uint64_t> loop_edges;
  for (std::size_t i = 0; i < n; ++i) {
    const PointId a = v[i], b = v[(i + 1) % n];
    loop_edges.insert(directed(a, b));
    const auto it = by_edge.find(directed(a, b));
    if (it == by_edge.end()) return {};
    const Triangle& t = patch[it->second];
    const FaceId face = only_triangle_on(triangles, vt, b, a);
    if (face == kNoPatchFace) return {};
    const Triangle& o = triangles[face];
    const Vec3 mine = triangle_normal(points[t[0]], points[t[1]], points[t[2]]);
    const Vec3 theirs = triangle_normal(points[o[0]], points[o[1]], points[o[2]]);
    if (const double angle = accurate_angle(mine, theirs); angle > fold_limit) {
      ++folds.folded_edges;
      if (angle > worst) worst = angle, folds.folded = face;
    }
  }
  if (folds.folded_edges > 0) return folds;

  // The inner edges are new to the mesh.
  for (const Triangle& t : patch)
    for (int k = 0; k < 3; ++k) {
      const PointId a = t[k], b = t[(k + 1) % 3];
      if (!loop_edges.contains(directed(a, b)) && edges.contains(a, b)) return {};
    }
  return {patch, kNoPatchFace};
}

}  // namespace crust::detail
