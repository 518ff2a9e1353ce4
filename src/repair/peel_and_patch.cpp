// Loops left open after ear cutting: polyline patches, peeling crumpled neighbours first.
#include "repair/peel_and_patch.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>

#include "crust/mesh/vertex_triangles.hpp"
#include "repair/boundary_loops.hpp"
#include "repair/ear_cutting.hpp"
#include "repair/hole_limits.hpp"
#include "repair/polyline_patch.hpp"
#include "repair/remove_marked.hpp"

namespace crust::detail {
namespace {

// Whether removing triangle f leaves each of its vertices in another triangle, and each vertex
// not on one of f's loop edges on no boundary (it would become a pinched vertex).
bool peelable(const std::vector<Triangle>& triangles, const VertexTriangles& vt, const std::vector<std::uint8_t>& removed,
              const std::vector<std::uint8_t>& on_boundary, const TracedLoop& loop, FaceId f) {
  const Triangle& t = triangles[f];
  const auto in_f = [&](PointId v) { return v == t[0] || v == t[1] || v == t[2]; };
  std::vector<PointId> on_loop_edge;
  for (std::size_t i = 0; i < loop.vertices.size(); ++i) {
    const PointId a = loop.vertices[i], b = loop.vertices[(i + 1) % loop.vertices.size()];
    if (in_f(a) && in_f(b)) on_loop_edge.insert(on_loop_edge.end(), {a, b});
  }
  for (const PointId v : t) {
    if (on_boundary[v] && std::find(on_loop_edge.begin(), on_loop_edge.end(), v) == on_loop_edge.end()) return false;
    std::size_t others = 0;
    for (const FaceId g : vt.of(v)) others += g != f && !removed[g];
    if (others == 0) return false;
  }
  return true;
}

}  // namespace

void close_by_peeling(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                      std::vector<Triangle>& triangles, const ClosingRules& rules, std::optional<PointLookup>& lookup,
                      HoleFillingStats& stats) {
  for (int round = 0; round < kPeelRounds; ++round) {
    const VertexTriangles vt = vertex_triangles(triangles, points.size());
    HoleLimits limits(triangles, points.size(), rules.max_edges, rules.closed_fraction, rules.gap_fraction);
    EdgeIndex edges(triangles, vt);
    const std::size_t input_triangles = triangles.size();
    std::vector<std::uint8_t> removed(input_triangles, 0);
    std::size_t peeled = 0;
    const std::vector<TracedLoop> loops = trace_loops(points, normals, triangles, vt);
    std::vector<std::uint8_t> on_boundary(points.size(), 0);
    for (const TracedLoop& loop : loops)
      for (const PointId v : loop.vertices) on_boundary[v] = 1;
    for (const TracedLoop& loop : loops) {
      const bool hole = is_hole(points, triangles, vt, loop.vertices, limits.of(loop.vertices[0]), true);
      const bool gap = !hole && loop.vertices.size() <= limits.gap_of(loop.vertices[0]);
      if (!hole && !gap) continue;
      if (std::any_of(loop.faces.begin(), loop.faces.end(), [&](FaceId f) { return removed[f] != 0; })) continue;
      const PolylinePatch patch = polyline_patch(points, triangles, vt, edges, loop, kHoleFoldLimit);
      if (!patch.triangles.empty()) {
        const std::size_t first = triangles.size();
        triangles.insert(triangles.end(), patch.triangles.begin(), patch.triangles.end());
        if (gap && !gap_patch_supported(points, triangles, first, vt, loop.vertices, rules.gap_support, lookup)) {
          triangles.resize(first);
          continue;
        }
        for (const Triangle& t : patch.triangles) edges.add_triangle(t);
        stats.triangles_added += patch.triangles.size();
        ++stats.polyline_filled;
        continue;
      }
      const std::size_t allowed = std::max<std::size_t>(1, loop.vertices.size() / 8);
      if (patch.folded == kNoPatchFace || patch.folded_edges > allowed) continue;
      if (!peelable(triangles, vt, removed, on_boundary, loop, patch.folded)) continue;
      removed[patch.folded] = 1;
      for (const PointId v : triangles[patch.folded]) on_boundary[v] = 1;
      ++peeled;
    }
    removed.resize(triangles.size(), 0);
    remove_marked(triangles, removed);
    stats.triangles_peeled += peeled;
    if (peeled == 0) break;
  }
}

}  // namespace crust::detail
