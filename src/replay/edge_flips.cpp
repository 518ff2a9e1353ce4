// The vertex splitter's edge flips: Delaunay legalization in the tangent plane after a
// split, and the unfolding of triangles that face against their neighbours.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/concurrent_vector.h>
#include <tbb/parallel_for.h>

#include "replay/split_geometry.hpp"
#include "replay/vertex_split.hpp"

namespace crust::replay {

using detail::folded;
using detail::incircle;
using detail::orient;
using detail::P2;

/// The triangles (w, x, y) and (z, y, x) of the edge facing corner c (w at c, z across);
/// none at a boundary or when they do not match.
std::optional<VertexSplitter::Quad> VertexSplitter::quad(std::uint32_t c) const {
  const std::uint32_t o = m_.opposite[c];
  if (o == kNoCorner || !enter(o / 3)) return std::nullopt;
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
  write_undoable(m_.vertex[c2], z);
  write_undoable(m_.vertex[o2], w);
  link(c, C);
  link(c1, o1);
  link(o, A);
  if (m_.vertex_corner[x] == o2) write_undoable(m_.vertex_corner[x], c1);
  if (m_.vertex_corner[y] == c2) write_undoable(m_.vertex_corner[y], o1);
}

void VertexSplitter::legalize(std::uint32_t w, const Plane2& plane) {
  if (!star(w, stack_)) return;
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
    if (!star(u, star_)) return;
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

bool VertexSplitter::folded_over(std::uint32_t t, Vec3* direction) const {
  if (reference_) {
    const Vec3 r = (*reference_)[m_.vertex[3 * t]] + (*reference_)[m_.vertex[3 * t + 1]] + (*reference_)[m_.vertex[3 * t + 2]];
    if (direction) *direction = r;
    return norm(r) > 0 && dot(m_.triangle_normal(t), r) <= 0;
  }
  if (!enter(t)) return false;
  // The neighbours are read too; beyond walls (a sequential replay) that is safe, as a
  // neighbour linked to a triangle in the region is in memory.
  if (!region_ || !region_->walls) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      if (m_.opposite[3 * t + i] != kNoCorner) require_in_region(m_.opposite[3 * t + i] / 3);
    }
  }
  return folded(m_, t, direction);
}

void VertexSplitter::unfold_all(const Region* walls) {
  region_ = walls;  // read concurrently below: enter() of a region with walls never throws
  // The folded triangles, found in parallel (read only), then mended in order; after the first
  // pass over the whole mesh, only the two rings of edge neighbours of what was found change.
  std::vector<std::uint32_t> candidates;
  for (int pass = 0; pass < 8; ++pass) {
    tbb::concurrent_vector<std::uint32_t> found;
    const auto check = [&](std::uint32_t t) {
      if (!m_.hole(t) && folded_over(t)) found.push_back(t);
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
      if (!folded_over(t, &around)) continue;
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
  region_ = nullptr;
}

/// Folded triangles among the two of corner c's edge and their neighbours.
int VertexSplitter::folds_near(std::uint32_t c) {
  const std::uint32_t o = m_.opposite[c];
  const std::uint32_t pair[2] = {c / 3, o == kNoCorner ? c / 3 : o / 3};
  int folds = 0;
  for (int i = 0; i < (pair[0] == pair[1] ? 1 : 2); ++i) {
    const std::uint32_t t = pair[i];
    folds += folded_over(t) ? 1 : 0;
    for (std::uint32_t k = 3 * t; k < 3 * t + 3; ++k) {
      const std::uint32_t n = m_.opposite[k];
      if (n != kNoCorner && n / 3 != pair[0] && n / 3 != pair[1]) folds += folded_over(n / 3) ? 1 : 0;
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
