// Hole filling (thesis 9.3, Figs. 9.18-9.20): every traced loop of up to max_hole_edges edges
// is closed by 3D ear cutting, larger loops (boundaries) only get the shape improvement.
//
// The mesh stays edge-manifold and consistently oriented: an ear runs along its two loop
// edges opposite to the triangles there, and its new edge (v_{i-1}, v_{i+1}) must not exist
// yet (checked against the input's vertex-triangle rows and the set of added edges), so
// every edge ends with at most two triangles.
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include "crust/repair/hole_filling.hpp"
#include "repair/gap_support.hpp"
#include "repair/hole_limits.hpp"
#include "repair/patch_closing.hpp"
#include "repair/peel_and_patch.hpp"
#include "repair/boundary_loops.hpp"
#include "repair/ear_cutting.hpp"

namespace crust {
namespace detail {
namespace {

std::uint64_t edge_key(PointId a, PointId b) {
  return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
}

}  // namespace

EarRules hole_rules(EarEvaluation evaluation) { return {evaluation, kHoleFoldLimit, std::numbers::pi, 3, true}; }

EarRules boundary_rules(EarEvaluation evaluation, std::size_t max_hole_edges) {
  return {evaluation, kBoundaryFoldLimit, kShapeMaxInnerAngle, std::max<std::size_t>(max_hole_edges + 1, 4), false};
}

bool EdgeIndex::contains(PointId a, PointId b) const {
  for (const FaceId f : rows_.of(a)) {
    const Triangle& t = triangles_[f];
    if (t[0] == b || t[1] == b || t[2] == b) return true;
  }
  return added_.contains(edge_key(a, b));
}

void EdgeIndex::add_triangle(const Triangle& t) {
  for (int k = 0; k < 3; ++k) added_.insert(edge_key(t[k], t[(k + 1) % 3]));
}

// Only for triangles added by the last cut of a loop: their edges were not in the set before
// (the loop's own edges are the input's, the diagonals were checked to be new).
void EdgeIndex::remove_triangle(const Triangle& t) {
  for (int k = 0; k < 3; ++k) added_.erase(edge_key(t[k], t[(k + 1) % 3]));
}

EarCutter::EarCutter(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, EdgeIndex& edges,
                     const TracedLoop& loop, const EarRules& rules)
    : points_(points), triangles_(triangles), edges_(edges), rules_(rules), vertex_(loop.vertices),
      face_out_(loop.faces), alive_(loop.vertices.size(), 1), blocked_(loop.vertices.size()),
      alive_count_(loop.vertices.size()) {
  const auto n = static_cast<std::uint32_t>(vertex_.size());
  next_.resize(n), prev_.resize(n), stamp_.assign(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) next_[i] = (i + 1) % n, prev_[i] = (i + n - 1) % n;
}

Vec3 EarCutter::face_normal(FaceId f) const {
  const Triangle& t = triangles_[f];
  return triangle_normal(points_[t[0]], points_[t[1]], points_[t[2]]);
}

EarCutter::Evaluation EarCutter::evaluate(std::uint32_t s) const {
  const std::uint32_t p = prev_[s], n = next_[s];
  const PointId a = vertex_[p], b = vertex_[s], c = vertex_[n];
  if (a == b || b == c || a == c) return rejected(EarRejection::degenerate);
  const EarGeometry g = ear_geometry(points_[a], points_[b], points_[c], face_normal(face_out_[p]),
                                     face_normal(face_out_[s]));
  if (g.degenerate) return rejected(EarRejection::degenerate);
  if (!(g.inner_angle < rules_.max_inner_angle)) return rejected(EarRejection::blunt);
  if (edges_.contains(a, c)) return rejected(EarRejection::existing_edge);
  if (std::max(g.fold_in, g.fold_out) > rules_.fold_limit) return rejected(EarRejection::overlap);
  if (const std::uint32_t q = enclosed_vertex(s, g); q != kNone) return {EarRejection::encloses_vertex, EarScore{}, q};
  return {EarRejection::none, ear_score(g, rules_.evaluation), kNone};
}

/// The first loop vertex near the ear at s that the ear encloses, kNone when there is none.
std::uint32_t EarCutter::enclosed_vertex(std::uint32_t s, const EarGeometry& g) const {
  const std::uint32_t p = prev_[s], n = next_[s];
  const bool whole_loop = alive_count_ <= 2 * kEnclosureWindow + 3;
  std::size_t steps = 0;
  for (std::uint32_t q = next_[n]; q != p && (whole_loop || steps < kEnclosureWindow); q = next_[q], ++steps)
    if (encloses(points_[vertex_[q]], s, g)) return q;
  if (whole_loop) return kNone;
  steps = 0;
  for (std::uint32_t q = prev_[p]; q != n && steps < kEnclosureWindow; q = prev_[q], ++steps)
    if (encloses(points_[vertex_[q]], s, g)) return q;
  return kNone;
}

/// Whether x lies in the ear's prism (height: its longest edge) over the closed triangle.
bool EarCutter::encloses(const Vec3& x, std::uint32_t s, const EarGeometry& g) const {
  const Vec3& a = points_[vertex_[prev_[s]]];
  const Vec3& b = points_[vertex_[s]];
  const Vec3& c = points_[vertex_[next_[s]]];
  if (x == a || x == b || x == c) return false;
  const double height = dot(x - a, g.normal);
  if (std::abs(height) > g.longest_edge) return false;
  const Vec3 y = x - g.normal * height;
  return dot(cross(b - a, y - a), g.normal) >= 0 && dot(cross(c - b, y - b), g.normal) >= 0 &&
         dot(cross(a - c, y - c), g.normal) >= 0;
}

/// Re-evaluates the ear at s: queued when valid, remembered by its enclosed vertex otherwise.
void EarCutter::refresh(std::uint32_t s) {
  ++stamp_[s];
  const Evaluation e = evaluate(s);
  if (e.why == EarRejection::none) heap_.push({e.score, s, stamp_[s]});
  if (e.why == EarRejection::encloses_vertex) blocked_[e.blocker].push_back(s);
}

bool EarCutter::pop_best(std::uint32_t& s) {
  while (!heap_.empty()) {
    const Entry top = heap_.top();
    heap_.pop();
    if (!alive_[top.slot] || top.stamp != stamp_[top.slot]) continue;
    // Edges added elsewhere in this loop (a loop through a vertex twice) may have made it invalid.
    if (evaluate(top.slot).why != EarRejection::none) {
      refresh(top.slot);
      continue;
    }
    s = top.slot;
    return true;
  }
  return false;
}

void EarCutter::cut(std::uint32_t s) {
  const std::uint32_t p = prev_[s], n = next_[s];
  const Triangle t{vertex_[p], vertex_[s], vertex_[n]};
  face_out_[p] = static_cast<FaceId>(triangles_.size());
  triangles_.push_back(t);
  edges_.add_triangle(t);
  alive_[s] = 0;
  --alive_count_;
  next_[p] = n, prev_[n] = p, some_alive_ = p;
  refresh(p);
  refresh(n);
  std::vector<std::uint32_t> freed;
  freed.swap(blocked_[s]);
  for (const std::uint32_t q : freed)
    if (alive_[q] && q != p && q != n) refresh(q);
}

/// The last triangle of a loop of three: its three neighbours must differ (else it would
/// duplicate one) and none may be folded onto.
bool EarCutter::close_last_triangle() {
  const std::uint32_t s = some_alive_, p = prev_[s], n = next_[s];
  const PointId a = vertex_[p], b = vertex_[s], c = vertex_[n];
  if (a == b || b == c || a == c) return false;
  if (face_out_[p] == face_out_[s] || face_out_[s] == face_out_[n] || face_out_[n] == face_out_[p]) return false;
  const EarGeometry g = ear_geometry(points_[a], points_[b], points_[c], face_normal(face_out_[p]),
                                     face_normal(face_out_[s]));
  if (g.degenerate) return false;
  const double fold_back = accurate_angle(g.normal, face_normal(face_out_[n]));
  if (std::max({g.fold_in, g.fold_out, fold_back}) > rules_.fold_limit) return false;
  triangles_.push_back({a, b, c});
  edges_.add_triangle({a, b, c});
  return true;
}

/// A loop of a few vertices left when every ear folds or encloses (a crumpled patch in noise):
/// closed by the fan from the vertex whose fan folds onto the fewest neighbours (then the
/// least), when its new edges are new to the mesh, no triangle is degenerate and not every
/// edge it shares with the mesh is folded (as fill_fits asks of patches). False: left open.
bool EarCutter::close_by_fan() {
  std::vector<std::uint32_t> ring;
  for (std::uint32_t s = some_alive_, k = 0; k < alive_count_; s = next_[s], ++k) ring.push_back(s);
  const std::size_t n = ring.size();
  if (n == 3 && (face_out_[ring[0]] == face_out_[ring[1]] || face_out_[ring[1]] == face_out_[ring[2]] ||
                 face_out_[ring[2]] == face_out_[ring[0]]))
    return false;  // the triangle would duplicate its only neighbour
  std::size_t best_folded = 3 * n, best_apex = n;
  double best_worst = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const PointId apex = vertex_[ring[a]];
    std::size_t folded = 0, shared = 0;
    double worst = 0;
    bool valid = true;
    for (std::size_t k = 1; k + 1 < n && valid; ++k) {
      const std::uint32_t i = ring[(a + k) % n], j = ring[(a + k + 1) % n];
      if (k + 1 < n - 1 && edges_.contains(apex, vertex_[j])) valid = false;  // an inner fan edge
      const Vec3 normal = triangle_normal(points_[apex], points_[vertex_[i]], points_[vertex_[j]]);
      if (!(norm(normal) > 0) || vertex_[i] == apex || vertex_[j] == apex) valid = false;
      std::vector<FaceId> against{face_out_[i]};  // the mesh across the fan's loop edges
      if (k == 1) against.push_back(face_out_[ring[a]]);
      if (k + 2 == n) against.push_back(face_out_[j]);
      for (const FaceId f : against) {
        const double fold = accurate_angle(normal, face_normal(f));
        ++shared;
        folded += fold > rules_.fold_limit ? 1 : 0;
        worst = std::max(worst, fold);
      }
    }
    if (!valid || folded >= shared) continue;
    if (folded < best_folded || (folded == best_folded && worst < best_worst))
      best_folded = folded, best_worst = worst, best_apex = a;
  }
  if (best_apex == n) return false;
  const PointId apex = vertex_[ring[best_apex]];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Triangle t{apex, vertex_[ring[(best_apex + k) % n]], vertex_[ring[(best_apex + k + 1) % n]]};
    triangles_.push_back(t);
    edges_.add_triangle(t);
  }
  return true;
}

CutResult EarCutter::run() {
  CutResult result;
  if (alive_count_ < 3) return result;
  if (alive_count_ > std::max<std::size_t>(rules_.min_vertices, 3))
    for (std::uint32_t s = 0; s < vertex_.size(); ++s) refresh(s);
  std::uint32_t s = 0;
  while (alive_count_ > std::max<std::size_t>(rules_.min_vertices, 3) && pop_best(s)) {
    cut(s);
    ++result.triangles_added;
  }
  if (rules_.close && alive_count_ == 3 && close_last_triangle()) {
    ++result.triangles_added;
    result.closed = true;
  } else if (rules_.close && rules_.fan_close && alive_count_ >= 3 && alive_count_ <= kFanCloseVertices &&
             close_by_fan()) {
    result.triangles_added += alive_count_ - 2;
    result.closed = true;
  }
  return result;
}

}  // namespace detail

namespace {

void take_back(std::vector<Triangle>& triangles, detail::EdgeIndex& edges, std::size_t first) {
  for (std::size_t t = first; t < triangles.size(); ++t) edges.remove_triangle(triangles[t]);
  triangles.resize(first);
}

// Sampling gaps: loops beyond the hole limit, up to `fraction` times the square root of their
// component's triangle count, that ear cutting closes with every new triangle near the points
// (within `support` local edge lengths); 0 = off.
struct GapRule {
  double fraction = 0;
  double support = 0;
};

// Closes a sampling-gap candidate by ear cutting and keeps the patch when it lies over points;
// otherwise takes it back (the loop is then a boundary like any other, until the peeling pass).
bool fill_gap(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, const VertexTriangles& vt,
              detail::EdgeIndex& edges, const detail::TracedLoop& loop, const detail::EarRules& rules, double support,
              std::optional<detail::PointLookup>& lookup) {
  const std::size_t first = triangles.size();
  if (detail::EarCutter(points, triangles, edges, loop, rules).run().closed &&
      detail::gap_patch_supported(points, triangles, first, vt, loop.vertices, support, lookup))
    return true;
  take_back(triangles, edges, first);
  return false;
}

struct FanPass {
  std::size_t max_edges;
  EarEvaluation evaluation;
  double closed_fraction;
  GapRule gaps;
};

// The last pass: holes and sampling-gap candidates still open after the patches and the
// peeling are cut again with the closing fan allowed (EarCutter::close_by_fan; a gap's patch
// must still lie over the points); what does not close is taken back.
void close_by_fans(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, std::vector<Triangle>& triangles,
                   const FanPass& pass, std::optional<detail::PointLookup>& lookup, HoleFillingStats& stats) {
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  detail::HoleLimits limits(triangles, points.size(), pass.max_edges, pass.closed_fraction, pass.gaps.fraction);
  const std::vector<detail::TracedLoop> loops = detail::trace_loops(points, normals, triangles, vt);
  detail::EdgeIndex edges(triangles, vt);
  detail::EarRules rules = detail::hole_rules(pass.evaluation);
  rules.fan_close = true;
  for (const detail::TracedLoop& loop : loops) {
    const std::size_t first = triangles.size();
    bool closed = false;
    if (detail::is_hole(points, triangles, vt, loop.vertices, limits.of(loop.vertices[0]), true)) {
      closed = detail::EarCutter(points, triangles, edges, loop, rules).run().closed;
      if (!closed) take_back(triangles, edges, first);
    } else if (loop.vertices.size() <= limits.gap_of(loop.vertices[0])) {
      closed = fill_gap(points, triangles, vt, edges, loop, rules, pass.gaps.support, lookup);
    }
    if (!closed) continue;
    ++stats.filled;
    ++stats.fan_closed;
    stats.triangles_added += triangles.size() - first;
  }
}

// With `improve_boundaries` (9.3 proper), loops are holes when both their edge count and
// their length in local edges are at most max_edges, and the other loops get the shape
// improvement; without (9.1's triangle holes), only the edge count decides and other loops
// are left alone.
HoleFillingStats fill(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                      std::vector<Triangle>& triangles, std::size_t max_edges, EarEvaluation evaluation,
                      bool improve_boundaries, double closed_fraction = 0, GapRule gaps = {}) {
  detail::check_triangle_indices(points, triangles, "hole filling");
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  detail::HoleLimits limits(triangles, points.size(), max_edges, closed_fraction, gaps.fraction);
  const std::vector<detail::TracedLoop> loops = detail::trace_loops(points, normals, triangles, vt);
  detail::EdgeIndex edges(triangles, vt);
  std::optional<detail::PointLookup> lookup;
  HoleFillingStats stats;
  stats.holes = loops.size();
  for (const detail::TracedLoop& loop : loops) {
    // The triangle holes of 9.1 (no improve_boundaries) are holes whatever their length.
    const bool hole =
        detail::is_hole(points, triangles, vt, loop.vertices, limits.of(loop.vertices[0]), improve_boundaries);
    if (!hole && improve_boundaries && loop.vertices.size() <= limits.gap_of(loop.vertices[0])) {
      const std::size_t before = triangles.size();
      if (fill_gap(points, triangles, vt, edges, loop, detail::hole_rules(evaluation), gaps.support, lookup)) {
        stats.triangles_added += triangles.size() - before;
        ++stats.filled;
        ++stats.gaps_filled;
        continue;
      }
      ++stats.gaps_unsupported;
    }
    if (!hole) {
      ++stats.left_open;
      if (!improve_boundaries) continue;
    }
    const detail::EarRules rules = hole ? detail::hole_rules(evaluation) : detail::boundary_rules(evaluation, max_edges);
    const detail::CutResult cut = detail::EarCutter(points, triangles, edges, loop, rules).run();
    stats.triangles_added += cut.triangles_added;
    if (hole) ++(cut.closed ? stats.filled : stats.partly_filled);
  }
  if (stats.partly_filled > 0 || stats.gaps_unsupported > 0)
    detail::close_by_patches(points, normals, triangles, {max_edges, closed_fraction, gaps.fraction, gaps.support},
                             lookup, stats);
  if (improve_boundaries) {
    detail::close_by_peeling(points, normals, triangles, {max_edges, closed_fraction, gaps.fraction, gaps.support},
                             lookup, stats);
    close_by_fans(points, normals, triangles, {max_edges, evaluation, closed_fraction, gaps}, lookup, stats);
  }
  return stats;
}

}  // namespace

HoleFillingStats fill_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                            std::vector<Triangle>& triangles, const RepairParams& params) {
  return fill(points, normals, triangles, static_cast<std::size_t>(std::max(params.max_hole_edges, 0)),
              params.ear_evaluation, true, params.max_hole_fraction,
              {params.max_gap_fraction, params.gap_support});
}

HoleFillingStats fill_small_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                  std::vector<Triangle>& triangles, std::size_t max_edges) {
  return fill(points, normals, triangles, max_edges, EarEvaluation::neighbour_angle, false);
}

}  // namespace crust
