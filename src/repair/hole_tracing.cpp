// Hole tracing (thesis 9.3, Fig. 9.17).
//
// The boundary edges (edges with one triangle) are collected once, turned around so that a
// loop runs opposite to its triangles, and sorted by their first vertex. A loop is traced by
// following unused edges; at a vertex with several candidates the half-space rule picks one.
//
// Our reading of the rule: arriving at v along p -> v (triangle t on that edge), the plane
// through the edge and t's normal splits space into t's side and the hole's side. Among the
// candidate edges on the hole's side take the one with the smallest angle to the edge v -> p;
// when there is none, the one with the biggest angle. Measured in the tangent plane at v this
// is "the smallest rotation from v -> p into the hole", which is what choose_next_edge
// computes: the tangent plane is the point normal's when it agrees with t's (its sign is
// taken from t), t's own plane otherwise.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <string>

#include "crust/util/error.hpp"
#include "crust/repair/hole_filling.hpp"
#include "mesh/fold_test.hpp"
#include "repair/boundary_loops.hpp"

namespace crust {
namespace detail {
namespace {

/// A point normal defines the tangent plane only when |cos| to the triangle's normal is at least this.
constexpr double kMinTangentAgreement = 0.5;

struct LoopEdge {
  PointId from, to;
  FaceId face;  // the only triangle on the edge; it traverses to -> from
};

/// The boundary edges in loop direction, sorted by their first vertex (found in parallel:
/// every stage of the hole filling traces the loops of the whole mesh again).
std::vector<LoopEdge> loop_edges(const VertexTriangles& vt, const std::vector<Triangle>& triangles) {
  tbb::enumerable_thread_specific<std::vector<LoopEdge>> found;
  const auto vertices = static_cast<PointId>(vt.offsets.size() - 1);
  tbb::parallel_for(tbb::blocked_range<PointId>(0, vertices, 8192), [&](const auto& r) {
    std::vector<LoopEdge>& mine = found.local();
    for (PointId a = r.begin(); a != r.end(); ++a)
      boundary_edges_at(triangles, vt, a, [&](PointId b, FaceId t) { mine.push_back({b, a, t}); });
  });
  std::vector<LoopEdge> edges;
  for (const std::vector<LoopEdge>& part : found) edges.insert(edges.end(), part.begin(), part.end());
  // The order the threads found them in does not matter: sorted by all three fields.
  std::sort(edges.begin(), edges.end(), [](const LoopEdge& x, const LoopEdge& y) {
    return x.from != y.from ? x.from < y.from : (x.to != y.to ? x.to < y.to : x.face < y.face);
  });
  return edges;
}

class LoopTracer {
 public:
  LoopTracer(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const std::vector<Triangle>& triangles,
             const VertexTriangles& vt)
      : points_(points), normals_(normals), triangles_(triangles), edges_(loop_edges(vt, triangles)),
        used_(edges_.size(), 0) {}

  std::vector<TracedLoop> run() {
    std::vector<TracedLoop> loops;
    for (std::uint32_t e = 0; e < edges_.size(); ++e) {
      if (used_[e]) continue;
      TracedLoop loop;
      if (trace_from(e, loop)) loops.push_back(std::move(loop));
    }
    return loops;
  }

 private:
  /// Indices of the edges leaving v: [first, last).
  std::pair<std::uint32_t, std::uint32_t> out_of(PointId v) const {
    const auto lo = std::lower_bound(edges_.begin(), edges_.end(), v, [](const LoopEdge& e, PointId x) { return e.from < x; });
    auto hi = lo;
    while (hi != edges_.end() && hi->from == v) ++hi;
    return {static_cast<std::uint32_t>(lo - edges_.begin()), static_cast<std::uint32_t>(hi - edges_.begin())};
  }

  /// Follows unused edges from `start` until it comes back; false when stuck (an
  /// inconsistently oriented input), the edges walked then stay used.
  bool trace_from(std::uint32_t start, TracedLoop& loop) {
    used_[start] = 1;
    loop.vertices = {edges_[start].from};
    loop.faces = {edges_[start].face};
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t cur = start, steps = 0; steps <= edges_.size(); ++steps) {
      candidates.clear();
      const auto [first, last] = out_of(edges_[cur].to);
      for (std::uint32_t e = first; e < last; ++e)
        if (!used_[e] || e == start) candidates.push_back(e);
      if (candidates.empty()) return false;
      const std::uint32_t next = candidates.size() == 1 ? candidates[0] : choose_next_edge(cur, candidates);
      if (next == start) return true;
      used_[next] = 1;
      loop.vertices.push_back(edges_[next].from);
      loop.faces.push_back(edges_[next].face);
      cur = next;
    }
    return false;
  }

  /// Unit normal of the tangent plane at v, oriented like `face_normal` (unit or zero).
  Vec3 tangent_normal(PointId v, const Vec3& face_normal) const {
    if (normals_.size() != points_.size() || !is_finite(normals_[v])) return face_normal;
    const Vec3 n = normalized(normals_[v]);
    if (face_normal == Vec3{}) return n;
    const double c = dot(n, face_normal);
    if (std::abs(c) < kMinTangentAgreement) return face_normal;
    return c < 0 ? -n : n;
  }

  /// The half-space rule of Fig. 9.17 for the edge after `in` (see the file comment).
  std::uint32_t choose_next_edge(std::uint32_t in, const std::vector<std::uint32_t>& candidates) const {
    const LoopEdge& e = edges_[in];
    const Triangle& t = triangles_[e.face];
    const Vec3& v = points_[e.to];
    const Vec3 n = tangent_normal(e.to, normalized(cross(points_[t[1]] - points_[t[0]], points_[t[2]] - points_[t[0]])));
    const Vec3 back = points_[e.from] - v;
    const Vec3 ref = normalized(back - n * dot(back, n));
    if (ref == Vec3{}) return candidates[0];
    const Vec3 hole_side = cross(ref, n);  // t lies on the other side (t runs v -> p counter-clockwise about n)
    std::uint32_t best = candidates[0];
    double best_rotation = 4 * std::numbers::pi;
    for (const std::uint32_t c : candidates) {
      const Vec3 d = points_[edges_[c].to] - v;
      double rotation = std::atan2(dot(d, hole_side), dot(d, ref));
      if (rotation < 0) rotation += 2 * std::numbers::pi;
      if (rotation < best_rotation) best_rotation = rotation, best = c;
    }
    return best;
  }

  const std::vector<Vec3>& points_;
  const std::vector<Vec3>& normals_;
  const std::vector<Triangle>& triangles_;
  std::vector<LoopEdge> edges_;
  std::vector<char> used_;
};

}  // namespace

std::vector<TracedLoop> trace_loops(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    const std::vector<Triangle>& triangles, const VertexTriangles& vt) {
  return LoopTracer(points, normals, triangles, vt).run();
}

void check_triangle_indices(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                            const char* caller) {
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (const PointId v : triangles[f])
      if (v >= points.size())
        throw geometry_error(std::string(caller) + ": triangle " + std::to_string(f) + " references point " +
                             std::to_string(v) + " but there are " + std::to_string(points.size()) + " points");
}

}  // namespace detail

std::vector<BoundaryLoop> trace_boundary_loops(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                               const std::vector<Triangle>& triangles) {
  detail::check_triangle_indices(points, triangles, "hole tracing");
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  std::vector<BoundaryLoop> loops;
  for (detail::TracedLoop& traced : detail::trace_loops(points, normals, triangles, vt))
    loops.push_back({std::move(traced.vertices)});
  return loops;
}

}  // namespace crust
