#include "crust/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/error.hpp"
#include "crust/merge_graph.hpp"
#include "io/mapped_file.hpp"
#include "replay/corner_mesh.hpp"

namespace crust {

namespace {

using replay::CornerMesh;
using replay::kNoCorner;

struct Plane2 {  // the tangent plane of a split: origin, axes, normal
  Vec3 o, e1, e2, n;
  std::array<double, 2> at(const Vec3& p) const { return {dot(p - o, e1), dot(p - o, e2)}; }
};

double orient(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// > 0 when d lies inside the circle through a, b, c (counter-clockwise).
double incircle(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c,
                const std::array<double, 2>& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

struct Stats {
  std::uint64_t splits = 0, flips = 0, sector_misses = 0, blocked_flips = 0, unfold_flips = 0, boundary_growths = 0, walk_blocked = 0, swapped_children = 0;
};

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

class Replayer {
 public:
  explicit Replayer(CornerMesh& m, const std::vector<Vec3>* reference = nullptr) : m_(m), reference_(reference) {}

  /// Vertex v (node p) becomes node a at pa; a new vertex for node b at pb.
  void split(std::uint32_t v, std::uint32_t node_a, Vec3 pa, std::uint32_t node_b, Vec3 pb);
  const Stats& stats() const { return stats_; }
  /// Unfolds every triangle that faces against its neighbours (once, at the end: each split
  /// unfolds its own surroundings already).
  void unfold_all();

 private:
  struct Location {
    std::uint32_t corner;
    bool boundary;                     // grow a triangle on the boundary edge facing `corner`
    std::uint32_t second = kNoCorner;  // and one on this boundary edge too (pb in the gap)
  };
  Plane2 tangent_plane(std::uint32_t v);
  int inversions_if_moved(const Plane2& plane, const Vec3& p);
  Location locate(std::uint32_t v, const Plane2& plane, const Vec3& pb);
  std::uint32_t grow_triangle(std::uint32_t e, std::uint32_t w);
  void split_triangle(std::uint32_t c0, std::uint32_t w);
  void legalize(std::uint32_t w, const Plane2& plane);
  /// The triangles (w, x, y) and (z, y, x) of the edge facing corner c (w at c, z across);
  /// none at a boundary or when they do not match.
  struct Quad {
    std::uint32_t w, x, y, z;
  };
  std::optional<Quad> quad(std::uint32_t c) const;
  bool try_flip(std::uint32_t c, const Plane2& plane);
  bool force_flip(std::uint32_t c, const Plane2& plane);
  void flip(std::uint32_t c);
  void unfold(std::uint32_t u, const Plane2& plane);
  int folds_near(std::uint32_t c);
  bool flip_if_fewer_folds(std::uint32_t c);
  bool has_edge(std::uint32_t a, std::uint32_t b);
  void link(std::uint32_t c, std::uint32_t o) {
    m_.opposite[c] = o;
    if (o != kNoCorner) m_.opposite[o] = c;
  }

  /// Folded: against the neighbours, or with reference vertex normals, against those.
  bool bad(std::uint32_t t, Vec3* direction = nullptr) const;

  CornerMesh& m_;
  const std::vector<Vec3>* reference_;  // per vertex, or null
  Stats stats_;
  std::vector<std::uint32_t> star_;
  std::vector<std::uint32_t> edge_star_;
  std::vector<std::uint32_t> stack_;
};

Plane2 Replayer::tangent_plane(std::uint32_t v) {
  m_.star(v, star_);
  Vec3 n{0, 0, 0};
  for (const std::uint32_t c : star_) n += m_.triangle_normal(c / 3);
  if (!(norm(n) > 0)) n = {0, 0, 1};
  n = n / norm(n);
  const Vec3 helper = std::fabs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized(cross(n, helper));
  return {m_.pos(v), e1, cross(n, e1), n};
}

/// Where the new vertex goes: a walk in the tangent plane from the star triangle whose
/// sector at v holds pb, across the edges pb lies beyond, ends in the triangle that holds pb
/// (split it) or at a boundary edge pb lies beyond (grow a triangle onto it). When pb is in
/// the gap between v's own two boundary edges, it grows onto both.
Replayer::Location Replayer::locate(std::uint32_t v, const Plane2& plane, const Vec3& pb) {
  const auto q = plane.at(pb);
  const auto P = [&](std::uint32_t corner) { return plane.at(m_.pos(m_.vertex[corner])); };
  // pb beyond the boundary edge facing corner e, so that (b, a, pb) is a proper triangle
  const auto beyond = [&](std::uint32_t e) {
    return m_.opposite[e] == kNoCorner && orient(P(CornerMesh::prev(e)), P(CornerMesh::next(e)), q) > 0;
  };
  const std::uint32_t last = CornerMesh::prev(star_.back()), first = CornerMesh::next(star_.front());
  if (last != first && beyond(last) && beyond(first)) return {last, true, first};

  const std::array<double, 2> pv = plane.at(m_.pos(v));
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

/// A new triangle (vertex[prev e], vertex[next e], w) on the boundary edge facing corner e.
std::uint32_t Replayer::grow_triangle(std::uint32_t e, std::uint32_t w) {
  const auto n = static_cast<std::uint32_t>(m_.vertex.size());
  m_.vertex.insert(m_.vertex.end(), {m_.vertex[CornerMesh::prev(e)], m_.vertex[CornerMesh::next(e)], w});
  m_.opposite.insert(m_.opposite.end(), 3, kNoCorner);
  link(n + 2, e);
  m_.vertex_corner[w] = n + 2;
  ++stats_.boundary_growths;
  return n + 2;
}

/// Splits the triangle of corner c0 (at v) into three around the new vertex w.
void Replayer::split_triangle(std::uint32_t c0, std::uint32_t w) {
  const std::uint32_t c[3] = {c0, CornerMesh::next(c0), CornerMesh::prev(c0)};
  const std::uint32_t v = m_.vertex[c[0]], x = m_.vertex[c[1]], y = m_.vertex[c[2]];
  // Edge (v, x) stays with the reused triangle and keeps its link.
  const std::uint32_t e0 = m_.opposite[c[0]], e1 = m_.opposite[c[1]];
  const auto a = static_cast<std::uint32_t>(m_.vertex.size());  // triangle (x, y, w)
  const std::uint32_t b = a + 3;                                 // triangle (y, v, w)
  m_.vertex.insert(m_.vertex.end(), {x, y, w, y, v, w});
  m_.opposite.insert(m_.opposite.end(), 6, kNoCorner);
  m_.vertex[c[2]] = w;  // the reused triangle: (v, x, w)
  link(c[0], a + 1);    // edge (x, w)
  link(c[1], b + 0);    // edge (w, v)
  link(a + 0, b + 1);   // edge (y, w)
  link(a + 2, e0);      // edge (x, y)
  link(b + 2, e1);      // edge (y, v)
  if (m_.vertex_corner[y] == c[2]) m_.vertex_corner[y] = a + 1;
  m_.vertex_corner[w] = c[2];
}

bool Replayer::has_edge(std::uint32_t a, std::uint32_t b) {
  m_.star(a, edge_star_);
  for (const std::uint32_t c : edge_star_) {
    if (m_.vertex[CornerMesh::next(c)] == b || m_.vertex[CornerMesh::prev(c)] == b) return true;
  }
  return false;
}

/// Flips the edge facing corner c (at the new vertex w) when the other triangle's apex z
/// lies in the circumcircle of (w, x, y) in the tangent plane, the quad is convex, the edge
/// (w, z) does not exist yet, and both new triangles face the plane's normal.
std::optional<Replayer::Quad> Replayer::quad(std::uint32_t c) const {
  const std::uint32_t o = m_.opposite[c];
  if (o == kNoCorner) return std::nullopt;
  const Quad q{m_.vertex[c], m_.vertex[CornerMesh::next(c)], m_.vertex[CornerMesh::prev(c)], m_.vertex[o]};
  if (q.z == q.w || m_.vertex[CornerMesh::next(o)] != q.y || m_.vertex[CornerMesh::prev(o)] != q.x) return std::nullopt;
  return q;
}

bool Replayer::try_flip(std::uint32_t c, const Plane2& plane) {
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
void Replayer::flip(std::uint32_t c) {
  const std::uint32_t o = m_.opposite[c];
  const std::uint32_t c1 = CornerMesh::next(c), c2 = CornerMesh::prev(c);
  const std::uint32_t o1 = CornerMesh::next(o), o2 = CornerMesh::prev(o);
  const std::uint32_t w = m_.vertex[c], x = m_.vertex[c1], y = m_.vertex[c2], z = m_.vertex[o];
  const std::uint32_t A = m_.opposite[c1], C = m_.opposite[o1];
  m_.vertex[c2] = z;
  m_.vertex[o2] = w;
  link(c, C);
  link(c1, o1);
  link(o, A);
  if (m_.vertex_corner[x] == o2) m_.vertex_corner[x] = c1;
  if (m_.vertex_corner[y] == c2) m_.vertex_corner[y] = o1;
}

void Replayer::legalize(std::uint32_t w, const Plane2& plane) {
  stack_.clear();
  m_.star(w, stack_);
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

/// Star triangles of v that would face backwards (in v's tangent plane) with v at p.
int Replayer::inversions_if_moved(const Plane2& plane, const Vec3& p) {
  int bad = 0;
  const auto at = plane.at(p);
  for (const std::uint32_t c : star_) {
    const auto x = plane.at(m_.pos(m_.vertex[CornerMesh::next(c)]));
    const auto y = plane.at(m_.pos(m_.vertex[CornerMesh::prev(c)]));
    bad += orient(at, x, y) <= 0 ? 1 : 0;
  }
  return bad;
}

void Replayer::split(std::uint32_t v, std::uint32_t node_a, Vec3 pa, std::uint32_t node_b, Vec3 pb) {
  // One child takes over the vertex (and its position): a, unless moving v to a would fold
  // its star and moving it to b would not. The other is inserted where it falls.
  {
    const Plane2 before = tangent_plane(v);
    if (star_.empty()) return;
    if (inversions_if_moved(before, pa) > 0 && inversions_if_moved(before, pb) == 0) {
      std::swap(pa, pb);
      std::swap(node_a, node_b);
      ++stats_.swapped_children;
    }
  }
  m_.node[v] = node_a;
  m_.position[v] = {static_cast<float>(pa.x), static_cast<float>(pa.y), static_cast<float>(pa.z)};
  const Plane2 plane = tangent_plane(v);
  if (star_.empty()) return;
  const Location at = locate(v, plane, pb);
  const auto w = static_cast<std::uint32_t>(m_.position.size());
  m_.position.push_back({static_cast<float>(pb.x), static_cast<float>(pb.y), static_cast<float>(pb.z)});
  m_.node.push_back(node_b);
  m_.vertex_corner.push_back(kNoCorner);
  if (!at.boundary) {
    split_triangle(at.corner, w);
  } else {
    const std::uint32_t first = grow_triangle(at.corner, w);  // its corner at w
    if (at.second != kNoCorner) {
      // Two triangles meeting at v: (u2, v, w) then (v, u1, w), sharing the edge (v, w).
      grow_triangle(at.second, w);
      link(CornerMesh::next(first), static_cast<std::uint32_t>(m_.vertex.size()) - 2);
    }
  }
  Plane2 at_w = plane;
  at_w.o = pb;
  legalize(w, at_w);
  unfold(w, at_w);
  unfold(v, at_w);
  ++stats_.splits;
}

/// Triangles around `u` that face against the plane's normal are flipped away where a flip
/// gives two triangles facing it, without an existing edge.
void Replayer::unfold(std::uint32_t u, const Plane2& plane) {
  for (int round = 0; round < 4; ++round) {
    m_.star(u, star_);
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
bool Replayer::force_flip(std::uint32_t c, const Plane2& plane) {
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

/// Triangles whose normal turns against the summed normal of their three neighbours.
std::uint64_t count_fold_overs(const CornerMesh& m) {
  std::uint64_t folds = 0;
  for (std::uint32_t t = 0; t < m.triangles(); ++t) folds += folded(m, t) ? 1 : 0;
  return folds;
}

bool Replayer::bad(std::uint32_t t, Vec3* direction) const {
  if (!reference_) return folded(m_, t, direction);
  const Vec3 r = (*reference_)[m_.vertex[3 * t]] + (*reference_)[m_.vertex[3 * t + 1]] + (*reference_)[m_.vertex[3 * t + 2]];
  if (direction) *direction = r;
  return norm(r) > 0 && dot(m_.triangle_normal(t), r) <= 0;
}

void Replayer::unfold_all() {
  for (int pass = 0; pass < 8; ++pass) {
    bool any = false;
    for (std::uint32_t t = 0; t < m_.triangles(); ++t) {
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
  }
}

/// Folded triangles among the two of corner c's edge and their neighbours.
int Replayer::folds_near(std::uint32_t c) {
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

bool Replayer::flip_if_fewer_folds(std::uint32_t c) {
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

}  // namespace

Mesh replay_merges(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid, Report& report) {
  StageTimer stage(report, "replay");
  const MergeGraphReader graph(decimation.merges);
  const io::MappedFile node_map(decimation.nodes);
  const auto* node = static_cast<const GraphNode*>(node_map.data());
  const std::uint64_t node_count = node_map.size() / sizeof(GraphNode);
  if (node_count >= kNoCorner) throw resource_error(decimation.nodes.string() + ": too many merge graph nodes for the replay");
  const auto node_pos = [&](std::uint64_t id) { return Vec3{node[id].x, node[id].y, node[id].z}; };

  CornerMesh m = replay::build_corner_mesh(reduced);
  m.node.resize(reduced.vertices.size());
  for (std::size_t v = 0; v < reduced.vertices.size(); ++v) {
    m.node[v] = static_cast<std::uint32_t>(reduced.vertex_input_index[v]);
    const Vec3 p = node_pos(m.node[v]);  // the same point, relative to the first grid's origin
    m.position[v] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
  }
  const std::uint64_t leaves = decimation.leaves;
  const auto reserve = [&] {  // the final sizes, so that the arrays never reallocate
    m.position.reserve(leaves);
    m.node.reserve(leaves);
    m.vertex_corner.reserve(leaves);
    m.vertex.reserve(6 * leaves + 64);
    m.opposite.reserve(6 * leaves + 64);
  };
  reserve();

  Replayer replayer(m);
  for (std::size_t it = graph.iterations(); it-- > 0;) {
    const std::vector<Merge> merges = graph.read(it);
    if (merges.empty()) continue;
    const std::uint64_t first = merges.front().parent;  // an iteration's parents are consecutive
    if (m.position.size() > (std::size_t{1} << 16)) {  // neighbours close in memory again
      replay::reorder_spatially(m);
      reserve();
    }
    const auto vertices = static_cast<std::uint32_t>(m.position.size());  // this level's vertices
    for (std::uint32_t v = 0; v < vertices; ++v) {
      const std::uint64_t k = m.node[v] - first;  // wraps for earlier nodes
      if (k >= merges.size()) continue;
      const Merge& mg = merges[k];
      replayer.split(v, static_cast<std::uint32_t>(mg.a), node_pos(mg.a), static_cast<std::uint32_t>(mg.b),
                     node_pos(mg.b));
    }
    spdlog::debug("replay of iteration {}: {} vertices", it + 1, m.position.size());
  }

  replayer.unfold_all();
  const Stats& s = replayer.stats();
  const std::uint64_t folds = count_fold_overs(m);
  const double bytes_per_vertex =
      static_cast<double>(m.position.capacity() * sizeof(replay::Float3) + m.node.capacity() * 4 +
                          m.vertex_corner.capacity() * 4 + m.vertex.capacity() * 4 + m.opposite.capacity() * 4) /
      static_cast<double>(std::max<std::size_t>(1, m.position.size()));
  // The mesh, freeing the corner table as it is copied out.
  Mesh out;
  out.origin = grid.origin();
  m.opposite = {};
  m.vertex_corner = {};
  out.vertices.reserve(m.position.size());
  for (std::size_t v = 0; v < m.position.size(); ++v) out.vertices.push_back(m.pos(static_cast<std::uint32_t>(v)));
  m.position = {};
  out.vertex_input_index.reserve(m.node.size());
  for (const std::uint32_t n : m.node) out.vertex_input_index.push_back(n < leaves ? grid.record(n).index : kNoInputIndex);
  m.node = {};
  out.triangles.reserve(m.triangles());
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    out.triangles.push_back({m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]});
  }
  m.vertex = {};
  stage.count("vertices", static_cast<double>(out.vertices.size()));
  stage.count("triangles", static_cast<double>(out.triangles.size()));
  stage.count("splits", static_cast<double>(s.splits));
  stage.count("flips", static_cast<double>(s.flips));
  stage.count("blocked_flips", static_cast<double>(s.blocked_flips));
  stage.count("unfold_flips", static_cast<double>(s.unfold_flips));
  stage.count("boundary_growths", static_cast<double>(s.boundary_growths));
  stage.count("walks_blocked", static_cast<double>(s.walk_blocked));
  stage.count("swapped_children", static_cast<double>(s.swapped_children));
  stage.count("sector_misses", static_cast<double>(s.sector_misses));
  stage.count("fold_overs", static_cast<double>(folds));
  stage.count("missing_leaves", static_cast<double>(leaves - std::min<std::uint64_t>(leaves, out.vertices.size())));
  stage.count("bytes_per_vertex", bytes_per_vertex);
  return out;
}

FoldRepair repair_fold_overs(Mesh& mesh, const std::vector<Vec3>* reference_normals) {
  CornerMesh m = replay::build_corner_mesh(mesh);
  m.node.assign(mesh.vertices.size(), 0);
  FoldRepair r;
  r.before = count_fold_overs(m);
  if (r.before == 0) return r;
  if (reference_normals) {  // first against the reference, then against the neighbours
    Replayer guided(m, reference_normals);
    guided.unfold_all();
    r.flips += guided.stats().unfold_flips;
  }
  Replayer replayer(m);
  replayer.unfold_all();
  r.after = count_fold_overs(m);
  r.flips += replayer.stats().unfold_flips;
  for (std::size_t t = 0; t < m.triangles(); ++t) mesh.triangles[t] = {m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]};
  return r;
}

}  // namespace crust
