#include "replay/vertex_split.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/concurrent_vector.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace crust::replay {

namespace {

using P2 = std::array<double, 2>;

double orient(const P2& a, const P2& b, const P2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// > 0 when d lies inside the circle through a, b, c (counter-clockwise).
double incircle(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

/// Whether triangle t faces against the sum of its edge neighbours' unit normals.
bool folded(const CornerMesh& m, std::uint32_t t, Vec3* around_out = nullptr) {
  Vec3 around{0, 0, 0};
  for (std::uint32_t i = 0; i < 3; ++i) {
    const std::uint32_t o = m.opposite[3 * t + i];
    if (o == kNoCorner) continue;
    const Vec3 n = m.triangle_normal(o / 3);
    if (norm(n) > 0) around += normalized(n);
  }
  if (around_out) *around_out = around;
  return norm(around) > 0 && dot(m.triangle_normal(t), around) < 0;
}

}  // namespace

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

bool VertexSplitter::split(std::uint32_t v, std::uint32_t node_a, std::uint32_t node_b, std::uint32_t w,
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
/// other), each triangle checked against the region before it is crossed.
void VertexSplitter::star(std::uint32_t v, std::vector<std::uint32_t>& out) const {
  out.clear();
  const std::uint32_t start = m_.vertex_corner[v];
  if (start == kNoCorner) return;
  need(start / 3);
  for (std::uint32_t c = start; out.size() < 4096;) {
    out.push_back(c);
    c = m_.swing(c);  // reads the links of a checked triangle only
    if (c == kNoCorner) break;
    if (c == start) return;
    need(c / 3);
  }
  // Open fan: prepend the corners the other way round.
  std::size_t back = 0;
  for (std::uint32_t c = m_.swing_back(start); c != kNoCorner && c != start && out.size() < 8192; c = m_.swing_back(c)) {
    need(c / 3);
    out.push_back(c);
    ++back;
  }
  std::reverse(out.end() - static_cast<std::ptrdiff_t>(back), out.end());
  std::rotate(out.begin(), out.end() - static_cast<std::ptrdiff_t>(back), out.end());
}

VertexSplitter::Plane2 VertexSplitter::tangent_plane(std::uint32_t v) {
  star(v, star_);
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

void VertexSplitter::split_unconfined(std::uint32_t v, std::uint32_t node_a, std::uint32_t node_b, std::uint32_t w,
                                      std::uint32_t t) {
  // One child takes over the vertex (and its position): a, unless moving v to a would fold
  // its star and moving it to b would not. The other is inserted where it falls.
  const auto node_pos = [&](std::uint32_t n) { return Vec3{m_.nodes[n].x, m_.nodes[n].y, m_.nodes[n].z}; };
  {
    const Plane2 before = tangent_plane(v);
    if (star_.empty()) return;  // not in the mesh: its children are missing leaves
    if (inversions_if_moved(before, node_pos(node_a)) > 0 && inversions_if_moved(before, node_pos(node_b)) == 0) {
      std::swap(node_a, node_b);
      ++stats_.swapped_children;
    }
  }
  put(m_.node[v], node_a);
  const Plane2 plane = tangent_plane(v);
  const Vec3 pb = node_pos(node_b);
  const Location at = locate(v, plane, pb);
  put(m_.node[w], node_b);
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
    need(t);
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
  std::vector<std::uint32_t> seen = queue;
  double nearest = std::numeric_limits<double>::infinity();
  Location grow{kNoCorner, true};
  for (std::size_t i = 0; i < queue.size() && i < 512; ++i) {
    const std::uint32_t tc = 3 * queue[i];
    need(queue[i]);
    for (std::uint32_t k = tc; k < tc + 3; ++k) {
      const std::uint32_t o = m_.opposite[k];
      if (o != kNoCorner && std::find(seen.begin(), seen.end(), o / 3) == seen.end()) {
        seen.push_back(o / 3);
        queue.push_back(o / 3);
      }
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
  put(m_.vertex[n], m_.vertex[CornerMesh::prev(e)]);
  put(m_.vertex[n + 1], m_.vertex[CornerMesh::next(e)]);
  put(m_.vertex[n + 2], w);
  link(n + 2, e);
  put(m_.vertex_corner[w], n + 2);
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
  for (std::uint32_t k = 0; k < 6; ++k) put(m_.vertex[a + k], corners[k]);
  put(m_.vertex[c[2]], w);  // the reused triangle: (v, x, w)
  link(c[0], a + 1);        // edge (x, w)
  link(c[1], b + 0);        // edge (w, v)
  link(a + 0, b + 1);       // edge (y, w)
  link(a + 2, e0);          // edge (x, y)
  link(b + 2, e1);          // edge (y, v)
  if (m_.vertex_corner[y] == c[2]) put(m_.vertex_corner[y], a + 1);
  put(m_.vertex_corner[w], c[2]);
}

bool VertexSplitter::has_edge(std::uint32_t a, std::uint32_t b) {
  star(a, edge_star_);
  for (const std::uint32_t c : edge_star_) {
    if (m_.vertex[CornerMesh::next(c)] == b || m_.vertex[CornerMesh::prev(c)] == b) return true;
  }
  return false;
}

/// The triangles (w, x, y) and (z, y, x) of the edge facing corner c (w at c, z across);
/// none at a boundary or when they do not match.
std::optional<VertexSplitter::Quad> VertexSplitter::quad(std::uint32_t c) const {
  const std::uint32_t o = m_.opposite[c];
  if (o == kNoCorner) return std::nullopt;
  need(o / 3);
  const Quad q{m_.vertex[c], m_.vertex[CornerMesh::next(c)], m_.vertex[CornerMesh::prev(c)], m_.vertex[o]};
  if (q.z == q.w || m_.vertex[CornerMesh::next(o)] != q.y || m_.vertex[CornerMesh::prev(o)] != q.x) return std::nullopt;
  return q;
}

/// Flips the edge facing corner c (at the new vertex w) when the other triangle's apex z
/// lies in the circumcircle of (w, x, y) in the tangent plane, the quad is convex, the edge
/// (w, z) does not exist yet, and both new triangles face the plane's normal.
bool VertexSplitter::try_flip(std::uint32_t c, const Plane2& plane) {
  const std::optional<Quad> q = quad(c);
  if (!q) return false;
  const auto [w, x, y, z] = *q;
  const auto pw = plane.at(m_.pos(w)), px = plane.at(m_.pos(x)), py = plane.at(m_.pos(y)), pz = plane.at(m_.pos(z));
  const bool sliver = orient(pw, px, py) <= 0;
  if (!sliver && incircle(pw, px, py, pz) <= 0) return false;
  if (orient(pw, px, pz) <= 0 || orient(pw, pz, py) <= 0) return ++stats_.blocked_flips, false;
  const Vec3 n1 = cross(m_.pos(x) - m_.pos(w), m_.pos(z) - m_.pos(w));
  const Vec3 n2 = cross(m_.pos(y) - m_.pos(z), m_.pos(w) - m_.pos(z));
  if (dot(n1, plane.n) <= 0 || dot(n2, plane.n) <= 0) return ++stats_.blocked_flips, false;
  if (has_edge(w, z)) return ++stats_.blocked_flips, false;
  flip(c);
  ++stats_.flips;
  return true;
}

/// (w, x, y) + (z, y, x) -> (w, x, z) + (z, y, w), w at corner c, z at opposite[c].
void VertexSplitter::flip(std::uint32_t c) {
  const std::uint32_t o = m_.opposite[c];
  const std::uint32_t c1 = CornerMesh::next(c), c2 = CornerMesh::prev(c);
  const std::uint32_t o1 = CornerMesh::next(o), o2 = CornerMesh::prev(o);
  const std::uint32_t w = m_.vertex[c], x = m_.vertex[c1], y = m_.vertex[c2], z = m_.vertex[o];
  const std::uint32_t A = m_.opposite[c1], C = m_.opposite[o1];
  put(m_.vertex[c2], z);
  put(m_.vertex[o2], w);
  link(c, C);
  link(c1, o1);
  link(o, A);
  if (m_.vertex_corner[x] == o2) put(m_.vertex_corner[x], c1);
  if (m_.vertex_corner[y] == c2) put(m_.vertex_corner[y], o1);
}

void VertexSplitter::legalize(std::uint32_t w, const Plane2& plane) {
  star(w, stack_);
  for (std::size_t guard = 0; !stack_.empty() && guard < 256; ++guard) {
    const std::uint32_t c = stack_.back();
    stack_.pop_back();
    if (m_.vertex[c] != w) continue;
    if (try_flip(c, plane)) {
      // After the flip: (w, x, z) with c at w, and (z, y, w) whose corner at w follows the
      // corner at y, which faces the new edge across from next(c).
      stack_.push_back(c);
      stack_.push_back(CornerMesh::next(m_.opposite[CornerMesh::next(c)]));
    }
  }
}

/// Triangles around `u` that face against the plane's normal are flipped away where a flip
/// gives two triangles facing it, without an existing edge.
void VertexSplitter::unfold(std::uint32_t u, const Plane2& plane) {
  for (int round = 0; round < 4; ++round) {
    star(u, star_);
    bool changed = false;
    for (const std::uint32_t c : star_) {
      const std::uint32_t t = c / 3;
      if (dot(m_.triangle_normal(t), plane.n) > 0) continue;
      for (std::uint32_t e = 3 * t; e < 3 * t + 3 && !changed; ++e) changed = force_flip(e, plane);
      for (std::uint32_t e = 3 * t; e < 3 * t + 3 && !changed; ++e) changed = flip_if_fewer_folds(e);
      if (changed) break;
    }
    if (!changed) return;
  }
}

/// Flips the edge facing corner c when both new triangles face the plane's normal and the new
/// edge does not exist yet.
bool VertexSplitter::force_flip(std::uint32_t c, const Plane2& plane) {
  const std::optional<Quad> q = quad(c);
  if (!q) return false;
  const auto [w, x, y, z] = *q;
  const Vec3 n1 = cross(m_.pos(x) - m_.pos(w), m_.pos(z) - m_.pos(w));
  const Vec3 n2 = cross(m_.pos(y) - m_.pos(z), m_.pos(w) - m_.pos(z));
  if (dot(n1, plane.n) <= 0 || dot(n2, plane.n) <= 0 || has_edge(w, z)) return false;
  flip(c);
  ++stats_.unfold_flips;
  return true;
}

bool VertexSplitter::bad(std::uint32_t t, Vec3* direction) const {
  if (reference_) {
    const Vec3 r = (*reference_)[m_.vertex[3 * t]] + (*reference_)[m_.vertex[3 * t + 1]] + (*reference_)[m_.vertex[3 * t + 2]];
    if (direction) *direction = r;
    return norm(r) > 0 && dot(m_.triangle_normal(t), r) <= 0;
  }
  need(t);
  for (std::uint32_t i = 0; i < 3; ++i) {
    if (m_.opposite[3 * t + i] != kNoCorner) need(m_.opposite[3 * t + i] / 3);
  }
  return folded(m_, t, direction);
}

void VertexSplitter::unfold_all() {
  // The folded triangles, found in parallel (read only), then mended in order; after the first
  // pass over the whole mesh, only the two rings of edge neighbours of what was found change.
  std::vector<std::uint32_t> candidates;
  for (int pass = 0; pass < 8; ++pass) {
    tbb::concurrent_vector<std::uint32_t> found;
    const auto check = [&](std::uint32_t t) {
      if (!m_.hole(t) && bad(t)) found.push_back(t);
    };
    if (pass == 0) {
      tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(m_.triangles())),
                        [&](const auto& r) {
                          for (std::uint32_t t = r.begin(); t < r.end(); ++t) check(t);
                        });
    } else {
      for (const std::uint32_t t : candidates) check(t);
    }
    std::vector<std::uint32_t> folds(found.begin(), found.end());
    std::sort(folds.begin(), folds.end());
    bool any = false;
    for (const std::uint32_t t : folds) {
      Vec3 around;
      if (!bad(t, &around)) continue;
      Plane2 plane;
      plane.n = normalized(around);
      bool fixed = false;
      for (std::uint32_t e = 3 * t; e < 3 * t + 3 && !fixed; ++e) fixed = force_flip(e, plane);
      // Else any flip of an edge of t or of its neighbours that leaves fewer folded triangles
      // among the triangles it touches and their neighbours.
      for (std::uint32_t k = 0; k < 3 && !fixed; ++k) {
        const std::uint32_t o = m_.opposite[3 * t + k];
        const std::uint32_t tris[2] = {t, o == kNoCorner ? t : o / 3};
        for (const std::uint32_t tt : tris) {
          for (std::uint32_t e = 3 * tt; e < 3 * tt + 3 && !fixed; ++e) fixed = flip_if_fewer_folds(e);
        }
      }
      any = any || fixed;
    }
    if (!any) break;
    candidates = folds;
    for (int ring = 0; ring < 2; ++ring) {
      const std::size_t end = candidates.size();
      for (std::size_t i = 0; i < end; ++i) {
        for (std::uint32_t k = 0; k < 3; ++k) {
          const std::uint32_t o = m_.opposite[3 * candidates[i] + k];
          if (o != kNoCorner) candidates.push_back(o / 3);
        }
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  }
}

/// Folded triangles among the two of corner c's edge and their neighbours.
int VertexSplitter::folds_near(std::uint32_t c) {
  const std::uint32_t o = m_.opposite[c];
  const std::uint32_t pair[2] = {c / 3, o == kNoCorner ? c / 3 : o / 3};
  int folds = 0;
  for (int i = 0; i < (pair[0] == pair[1] ? 1 : 2); ++i) {
    const std::uint32_t t = pair[i];
    folds += bad(t) ? 1 : 0;
    for (std::uint32_t k = 3 * t; k < 3 * t + 3; ++k) {
      const std::uint32_t n = m_.opposite[k];
      if (n != kNoCorner && n / 3 != pair[0] && n / 3 != pair[1]) folds += bad(n / 3) ? 1 : 0;
    }
  }
  return folds;
}

bool VertexSplitter::flip_if_fewer_folds(std::uint32_t c) {
  const std::optional<Quad> q = quad(c);
  if (!q || has_edge(q->w, q->z)) return false;
  const int before = folds_near(c);
  flip(c);  // the new edge faces next(c) now
  if (folds_near(CornerMesh::next(c)) < before) {
    ++stats_.unfold_flips;
    return true;
  }
  flip(CornerMesh::next(c));  // back to the two triangles there were
  return false;
}

}  // namespace crust::replay
