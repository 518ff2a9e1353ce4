#include "replay/vertex_split.hpp"

#include "replay/split_geometry.hpp"

#include <algorithm>
#include <unordered_set>
#include <cmath>
#include <functional>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/concurrent_vector.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace crust::replay {

using detail::folded;
using detail::incircle;
using detail::orient;
using detail::P2;

std::vector<std::uint32_t> fold_over_triangles(const CornerMesh& m) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t t = 0; t < m.triangles(); ++t)
    if (!m.hole(t) && folded(m, t)) out.push_back(t);
  return out;
}

SplitStats& SplitStats::operator+=(const SplitStats& o) {
  splits += o.splits, flips += o.flips, sector_misses += o.sector_misses, blocked_flips += o.blocked_flips;
  unfold_flips += o.unfold_flips, boundary_growths += o.boundary_growths, walk_blocked += o.walk_blocked;
  swapped_children += o.swapped_children;
  return *this;
}

std::uint64_t count_fold_overs(const CornerMesh& m) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(m.triangles())), std::uint64_t{0},
      [&](const auto& r, std::uint64_t folds) {
        for (std::uint32_t t = r.begin(); t < r.end(); ++t) folds += !m.hole(t) && folded(m, t) ? 1 : 0;
        return folds;
      },
      std::plus<>());
}

bool VertexSplitter::split(std::uint32_t v, CompactNodeId node_a, CompactNodeId node_b, std::uint32_t w,
                           std::uint32_t t, const Region* region) {
  if (!region) {
    split_unconfined(v, node_a, node_b, w, t);
    return true;
  }
  region_ = region;
  undo_.clear();
  const SplitStats before = stats_;
  try {
    split_unconfined(v, node_a, node_b, w, t);
  } catch (const Outside&) {
    for (auto it = undo_.rbegin(); it != undo_.rend(); ++it) *it->first = it->second;
    stats_ = before;
    region_ = nullptr;
    return false;
  }
  region_ = nullptr;
  return true;
}

/// The corners of vertex v in swing order (a boundary vertex: from one boundary edge to the
/// other), each triangle checked against the region before it is crossed; false (with walls)
/// when one is outside it.
bool VertexSplitter::star(std::uint32_t v, std::vector<std::uint32_t>& out) const {
  out.clear();
  const std::uint32_t start = m_.vertex_corner[v];
  if (start == kNoCorner) return true;
  if (!enter(start / 3)) return false;
  for (std::uint32_t c = start; out.size() < 4096;) {
    out.push_back(c);
    c = m_.swing(c);  // reads the links of a checked triangle only
    if (c == kNoCorner) break;
    if (c == start) return true;
    if (!enter(c / 3)) return false;
  }
  // Open fan: prepend the corners the other way round.
  std::size_t back = 0;
  for (std::uint32_t c = m_.swing_back(start); c != kNoCorner && c != start && out.size() < 8192; c = m_.swing_back(c)) {
    if (!enter(c / 3)) return false;
    out.push_back(c);
    ++back;
  }
  std::reverse(out.end() - static_cast<std::ptrdiff_t>(back), out.end());
  std::rotate(out.begin(), out.end() - static_cast<std::ptrdiff_t>(back), out.end());
  return true;
}

VertexSplitter::Plane2 VertexSplitter::tangent_plane(std::uint32_t v) {
  if (!star(v, star_)) throw Outside{};  // a split needs the whole star, walls or not
  Vec3 n{0, 0, 0};
  for (const std::uint32_t c : star_) n += m_.triangle_normal(c / 3);
  if (!(norm(n) > 0)) n = {0, 0, 1};
  n = n / norm(n);
  const Vec3 helper = std::fabs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized(cross(n, helper));
  return {m_.pos(v), e1, cross(n, e1), n};
}

/// Star triangles of v (star_) that would face backwards in v's tangent plane with v at p.
int VertexSplitter::inversions_if_moved(const Plane2& plane, const Vec3& p) const {
  int bad = 0;
  const auto at = plane.at(p);
  for (const std::uint32_t c : star_) {
    const auto x = plane.at(m_.pos(m_.vertex[CornerMesh::next(c)]));
    const auto y = plane.at(m_.pos(m_.vertex[CornerMesh::prev(c)]));
    bad += orient(at, x, y) <= 0 ? 1 : 0;
  }
  return bad;
}

void VertexSplitter::split_unconfined(std::uint32_t v, CompactNodeId node_a, CompactNodeId node_b, std::uint32_t w,
                                      std::uint32_t t) {
  // One child takes over the vertex (and its position): a, unless moving v to a would fold
  // its star and moving it to b would not. The other is inserted where it falls.
  const auto node_pos = [&](CompactNodeId n) {
    const GraphNode& g = m_.nodes[n.value];
    return Vec3{g.x, g.y, g.z};
  };
  {
    const Plane2 before = tangent_plane(v);
    if (star_.empty()) return;  // not in the mesh: its children are missing leaves
    if (inversions_if_moved(before, node_pos(node_a)) > 0 && inversions_if_moved(before, node_pos(node_b)) == 0) {
      std::swap(node_a, node_b);
      ++stats_.swapped_children;
    }
  }
  write_undoable(m_.node[v], node_a);
  const Plane2 plane = tangent_plane(v);
  const Vec3 pb = node_pos(node_b);
  const Location at = locate(v, plane, pb);
  write_undoable(m_.node[w], node_b);
  if (!at.boundary) {
    split_triangle(at.corner, w, t);
  } else {
    const std::uint32_t first = grow_triangle(at.corner, w, t);  // its corner at w
    if (at.second != kNoCorner) {
      // Two triangles meeting at v: (u2, v, w) then (v, u1, w), sharing the edge (v, w).
      grow_triangle(at.second, w, t + 1);
      link(CornerMesh::next(first), 3 * (t + 1) + 1);
    }
  }
  Plane2 at_w = plane;
  at_w.o = pb;
  legalize(w, at_w);
  unfold(w, at_w);
  unfold(v, at_w);
  ++stats_.splits;
}

/// Where the new vertex goes: a walk in the tangent plane from the star triangle whose
/// sector at v holds pb, across the edges pb lies beyond, ends in the triangle that holds pb
/// (split it) or at a boundary edge pb lies beyond (grow a triangle onto it). When pb is in
/// the gap between v's own two boundary edges, it grows onto both.
VertexSplitter::Location VertexSplitter::locate(std::uint32_t v, const Plane2& plane, const Vec3& pb) {
  const auto q = plane.at(pb);
  const auto P = [&](std::uint32_t corner) { return plane.at(m_.pos(m_.vertex[corner])); };
  // pb beyond the boundary edge facing corner e, so that (b, a, pb) is a proper triangle
  const auto beyond = [&](std::uint32_t e) {
    return m_.opposite[e] == kNoCorner && orient(P(CornerMesh::prev(e)), P(CornerMesh::next(e)), q) > 0;
  };
  const std::uint32_t last = CornerMesh::prev(star_.back()), first = CornerMesh::next(star_.front());
  if (last != first && beyond(last) && beyond(first)) return {last, true, first};

  const P2 pv = plane.at(m_.pos(v));
  std::uint32_t t = star_.front() / 3;
  double best_gap = std::numeric_limits<double>::infinity();
  const double aq = std::atan2(q[1] - pv[1], q[0] - pv[0]);
  for (const std::uint32_t c : star_) {
    const auto x = P(CornerMesh::next(c)), y = P(CornerMesh::prev(c));
    if (orient(pv, x, y) > 0 && orient(pv, x, q) >= 0 && orient(pv, q, y) >= 0) {
      t = c / 3;
      best_gap = -1;
      break;
    }
    for (const auto& e : {x, y}) {
      double gap = std::fabs(std::atan2(e[1] - pv[1], e[0] - pv[0]) - aq);
      gap = std::fmin(gap, 2 * M_PI - gap);
      if (gap < best_gap) best_gap = gap, t = c / 3;
    }
  }
  const std::uint32_t start = t;
  for (int step = 0; step < 64; ++step) {
    if (!enter(t)) {
      ++stats_.walk_blocked;
      break;
    }
    const std::uint32_t c = 3 * t;
    if (orient(P(c), P(c + 1), P(c + 2)) <= 0 || dot(m_.triangle_normal(t), plane.n) <= 0) {
      ++stats_.walk_blocked;
      break;
    }
    std::uint32_t exit = kNoCorner;
    for (std::uint32_t k = c; k < c + 3 && exit == kNoCorner; ++k) {
      if (orient(P(CornerMesh::next(k)), P(CornerMesh::prev(k)), q) < 0) exit = k;
    }
    if (exit == kNoCorner) return {c, false};  // inside (or on an edge of) t
    if (m_.opposite[exit] == kNoCorner) return {exit, true};
    t = m_.opposite[exit] / 3;
  }
  // The walk met a folded or steep triangle: search the triangles around v breadth first
  // (up to 512, across edges) for one that holds pb, else the nearest boundary edge beyond.
  std::vector<std::uint32_t> queue;
  for (const std::uint32_t c : star_) queue.push_back(c / 3);
  std::unordered_set<std::uint32_t> seen(queue.begin(), queue.end());  // up to 512 * 3: not a linear search
  double nearest = std::numeric_limits<double>::infinity();
  Location grow{kNoCorner, true};
  for (std::size_t i = 0; i < queue.size() && i < 512; ++i) {
    const std::uint32_t tc = 3 * queue[i];
    if (!enter(queue[i])) continue;
    for (std::uint32_t k = tc; k < tc + 3; ++k) {
      const std::uint32_t o = m_.opposite[k];
      if (o != kNoCorner && seen.insert(o / 3).second) queue.push_back(o / 3);
    }
    if (orient(P(tc), P(tc + 1), P(tc + 2)) <= 0 || dot(m_.triangle_normal(tc / 3), plane.n) <= 0) continue;
    bool in = true;
    for (std::uint32_t k = tc; k < tc + 3; ++k) {
      const bool out = orient(P(CornerMesh::next(k)), P(CornerMesh::prev(k)), q) < 0;
      in = in && !out;
      if (out && beyond(k)) {
        const auto a = P(CornerMesh::next(k)), b = P(CornerMesh::prev(k));
        const double d = std::hypot((a[0] + b[0]) / 2 - q[0], (a[1] + b[1]) / 2 - q[1]);
        if (d < nearest) nearest = d, grow.corner = k;
      }
    }
    if (in) return {tc, false};
  }
  if (grow.corner != kNoCorner) return grow;
  ++stats_.sector_misses;
  return {3 * start, false};
}

/// A new triangle t = (vertex[prev e], vertex[next e], w) on the boundary edge facing corner
/// e; returns its corner at w.
std::uint32_t VertexSplitter::grow_triangle(std::uint32_t e, std::uint32_t w, std::uint32_t t) {
  const std::uint32_t n = 3 * t;
  write_undoable(m_.vertex[n], m_.vertex[CornerMesh::prev(e)]);
  write_undoable(m_.vertex[n + 1], m_.vertex[CornerMesh::next(e)]);
  write_undoable(m_.vertex[n + 2], w);
  link(n + 2, e);
  write_undoable(m_.vertex_corner[w], n + 2);
  ++stats_.boundary_growths;
  return n + 2;
}

/// Splits the triangle of corner c0 (at v) into three around the new vertex w: the triangle
/// itself and the slots t and t + 1.
void VertexSplitter::split_triangle(std::uint32_t c0, std::uint32_t w, std::uint32_t t) {
  const std::uint32_t c[3] = {c0, CornerMesh::next(c0), CornerMesh::prev(c0)};
  const std::uint32_t v = m_.vertex[c[0]], x = m_.vertex[c[1]], y = m_.vertex[c[2]];
  // Edge (v, x) stays with the reused triangle and keeps its link.
  const std::uint32_t e0 = m_.opposite[c[0]], e1 = m_.opposite[c[1]];
  const std::uint32_t a = 3 * t;  // triangle (x, y, w)
  const std::uint32_t b = a + 3;  // triangle (y, v, w)
  const std::uint32_t corners[6] = {x, y, w, y, v, w};
  for (std::uint32_t k = 0; k < 6; ++k) write_undoable(m_.vertex[a + k], corners[k]);
  write_undoable(m_.vertex[c[2]], w);  // the reused triangle: (v, x, w)
  link(c[0], a + 1);        // edge (x, w)
  link(c[1], b + 0);        // edge (w, v)
  link(a + 0, b + 1);       // edge (y, w)
  link(a + 2, e0);          // edge (x, y)
  link(b + 2, e1);          // edge (y, v)
  if (m_.vertex_corner[y] == c[2]) write_undoable(m_.vertex_corner[y], a + 1);
  write_undoable(m_.vertex_corner[w], c[2]);
}

bool VertexSplitter::has_edge(std::uint32_t a, std::uint32_t b) {
  if (!star(a, edge_star_)) return true;  // beyond a wall: as if it existed (no flip)
  for (const std::uint32_t c : edge_star_) {
    if (m_.vertex[CornerMesh::next(c)] == b || m_.vertex[CornerMesh::prev(c)] == b) return true;
  }
  return false;
}

}  // namespace crust::replay
