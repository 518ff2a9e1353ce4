#include "crust/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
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
  std::uint64_t splits = 0, flips = 0, sector_misses = 0, blocked_flips = 0, unfold_flips = 0;
};

class Replayer {
 public:
  explicit Replayer(CornerMesh& m) : m_(m) {}

  /// Vertex v (node p) becomes node a at pa; a new vertex for node b at pb.
  void split(std::uint32_t v, std::uint32_t node_a, const Vec3& pa, std::uint32_t node_b, const Vec3& pb);
  const Stats& stats() const { return stats_; }

 private:
  Plane2 tangent_plane(std::uint32_t v);
  std::uint32_t locate(std::uint32_t v, const Plane2& plane, const Vec3& pb);
  std::uint32_t split_triangle(std::uint32_t c0, std::uint32_t w);
  void legalize(std::uint32_t w, const Plane2& plane, std::uint32_t first_corner);
  bool try_flip(std::uint32_t c, const Plane2& plane);
  bool force_flip(std::uint32_t c, const Plane2& plane);
  void flip(std::uint32_t c);
  void unfold(std::uint32_t u, const Plane2& plane);
  bool has_edge(std::uint32_t a, std::uint32_t b);
  void link(std::uint32_t c, std::uint32_t o) {
    m_.opposite[c] = o;
    if (o != kNoCorner) m_.opposite[o] = c;
  }

  CornerMesh& m_;
  Stats stats_;
  std::vector<std::uint32_t> star_;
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

/// A corner of the triangle that holds pb in the tangent plane: among the star of v and the
/// triangles across its outer edges; failing that, the star triangle whose sector at v is
/// nearest in angle (a point over a boundary gap or a folded star).
std::uint32_t Replayer::locate(std::uint32_t v, const Plane2& plane, const Vec3& pb) {
  const auto q = plane.at(pb);
  const auto inside = [&](std::uint32_t t) {
    const auto a = plane.at(m_.pos(m_.vertex[3 * t])), b = plane.at(m_.pos(m_.vertex[3 * t + 1])),
               c = plane.at(m_.pos(m_.vertex[3 * t + 2]));
    return orient(a, b, c) > 0 && orient(a, b, q) >= 0 && orient(b, c, q) >= 0 && orient(c, a, q) >= 0 &&
           dot(m_.triangle_normal(t), plane.n) > 0;
  };
  for (const std::uint32_t c : star_)
    if (inside(c / 3)) return c;
  for (const std::uint32_t c : star_) {
    const std::uint32_t o = m_.opposite[c];  // across the edge facing v
    if (o != kNoCorner && inside(o / 3)) return o;
  }
  const std::array<double, 2> zero = plane.at(m_.pos(v));
  std::uint32_t best = star_.front();
  double best_gap = std::numeric_limits<double>::infinity();
  const double aq = std::atan2(q[1] - zero[1], q[0] - zero[0]);
  for (const std::uint32_t c : star_) {
    for (const std::uint32_t e : {CornerMesh::next(c), CornerMesh::prev(c)}) {
      const auto p = plane.at(m_.pos(m_.vertex[e]));
      double gap = std::fabs(std::atan2(p[1] - zero[1], p[0] - zero[0]) - aq);
      gap = std::fmin(gap, 2 * M_PI - gap);
      if (gap < best_gap) best_gap = gap, best = c;
    }
  }
  ++stats_.sector_misses;
  return best;
}

/// Splits the triangle of corner c0 (at v) into three around the new vertex w; returns the
/// corner at w of the first new triangle (the three are c2, a2, b2 in the code below).
std::uint32_t Replayer::split_triangle(std::uint32_t c0, std::uint32_t w) {
  const std::uint32_t t = c0 / 3;
  const std::uint32_t c[3] = {3 * t + (c0 % 3), CornerMesh::next(c0), CornerMesh::prev(c0)};
  const std::uint32_t v = m_.vertex[c[0]], x = m_.vertex[c[1]], y = m_.vertex[c[2]];
  const std::uint32_t e0 = m_.opposite[c[0]], e1 = m_.opposite[c[1]], e2 = m_.opposite[c[2]];
  (void)e2;  // (v, x) stays with the reused triangle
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
  (void)v;
  return c[2];
}

bool Replayer::has_edge(std::uint32_t a, std::uint32_t b) {
  std::vector<std::uint32_t> s;
  m_.star(a, s);
  for (const std::uint32_t c : s) {
    if (m_.vertex[CornerMesh::next(c)] == b || m_.vertex[CornerMesh::prev(c)] == b) return true;
  }
  return false;
}

/// Flips the edge facing corner c (at the new vertex w) when the other triangle's apex z
/// lies in the circumcircle of (w, x, y) in the tangent plane, the quad is convex, the edge
/// (w, z) does not exist yet, and both new triangles face the plane's normal.
bool Replayer::try_flip(std::uint32_t c, const Plane2& plane) {
  const std::uint32_t o = m_.opposite[c];
  if (o == kNoCorner) return false;
  const std::uint32_t c1 = CornerMesh::next(c), c2 = CornerMesh::prev(c);
  const std::uint32_t o1 = CornerMesh::next(o), o2 = CornerMesh::prev(o);
  const std::uint32_t w = m_.vertex[c], x = m_.vertex[c1], y = m_.vertex[c2], z = m_.vertex[o];
  if (z == w || m_.vertex[o1] != y || m_.vertex[o2] != x) return false;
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

void Replayer::legalize(std::uint32_t w, const Plane2& plane, std::uint32_t first_corner) {
  stack_.clear();
  m_.star(w, stack_);
  (void)first_corner;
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

void Replayer::split(std::uint32_t v, std::uint32_t node_a, const Vec3& pa, std::uint32_t node_b, const Vec3& pb) {
  // Child a takes over the vertex (and its position), child b is inserted where it falls.
  m_.node[v] = node_a;
  m_.position[v] = {static_cast<float>(pa.x), static_cast<float>(pa.y), static_cast<float>(pa.z)};
  const Plane2 plane = tangent_plane(v);
  if (star_.empty()) return;
  const std::uint32_t c0 = locate(v, plane, pb);
  const auto w = static_cast<std::uint32_t>(m_.position.size());
  m_.position.push_back({static_cast<float>(pb.x), static_cast<float>(pb.y), static_cast<float>(pb.z)});
  m_.node.push_back(node_b);
  m_.vertex_corner.push_back(kNoCorner);
  const std::uint32_t cw = split_triangle(c0, w);
  Plane2 at_w = plane;
  at_w.o = pb;
  legalize(w, at_w, cw);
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
      if (changed) break;
    }
    if (!changed) return;
  }
}

/// Flips the edge facing corner c when both new triangles face the plane's normal and the new
/// edge does not exist yet.
bool Replayer::force_flip(std::uint32_t c, const Plane2& plane) {
  const std::uint32_t o = m_.opposite[c];
  if (o == kNoCorner) return false;
  const std::uint32_t c1 = CornerMesh::next(c), c2 = CornerMesh::prev(c);
  const std::uint32_t o1 = CornerMesh::next(o), o2 = CornerMesh::prev(o);
  const std::uint32_t w = m_.vertex[c], x = m_.vertex[c1], y = m_.vertex[c2], z = m_.vertex[o];
  if (z == w || m_.vertex[o1] != y || m_.vertex[o2] != x) return false;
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
  for (std::uint32_t t = 0; t < m.triangles(); ++t) {
    const Vec3 n = m.triangle_normal(t);
    Vec3 around{0, 0, 0};
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t o = m.opposite[3 * t + i];
      if (o != kNoCorner) around += normalized(m.triangle_normal(o / 3));
    }
    if (norm(around) > 0 && dot(n, around) < 0) ++folds;
  }
  return folds;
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
  m.position.reserve(leaves);
  m.node.reserve(leaves);
  m.vertex_corner.reserve(leaves);
  m.vertex.reserve(6 * leaves + 64);
  m.opposite.reserve(6 * leaves + 64);

  Replayer replayer(m);
  std::unordered_map<std::uint32_t, std::uint32_t> merge_of;  // parent node -> merge
  for (std::size_t it = graph.iterations(); it-- > 0;) {
    const std::vector<Merge> merges = graph.read(it);
    merge_of.clear();
    merge_of.reserve(merges.size());
    for (std::uint32_t i = 0; i < merges.size(); ++i) merge_of.emplace(static_cast<std::uint32_t>(merges[i].parent), i);
    const auto vertices = static_cast<std::uint32_t>(m.position.size());  // this level's vertices
    for (std::uint32_t v = 0; v < vertices; ++v) {
      const auto found = merge_of.find(m.node[v]);
      if (found == merge_of.end()) continue;
      const Merge& mg = merges[found->second];
      replayer.split(v, static_cast<std::uint32_t>(mg.a), node_pos(mg.a), static_cast<std::uint32_t>(mg.b),
                     node_pos(mg.b));
    }
    spdlog::debug("replay of iteration {}: {} vertices", it + 1, m.position.size());
  }

  Mesh out;
  out.origin = grid.origin();
  out.vertices.reserve(m.position.size());
  out.vertex_input_index.reserve(m.position.size());
  for (std::size_t v = 0; v < m.position.size(); ++v) {
    out.vertices.push_back(m.pos(static_cast<std::uint32_t>(v)));
    out.vertex_input_index.push_back(m.node[v] < leaves ? grid.record(m.node[v]).index : kNoInputIndex);
  }
  out.triangles.reserve(m.triangles());
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    out.triangles.push_back({m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]});
  }
  const Stats& s = replayer.stats();
  const std::uint64_t folds = count_fold_overs(m);
  stage.count("vertices", static_cast<double>(out.vertices.size()));
  stage.count("triangles", static_cast<double>(out.triangles.size()));
  stage.count("splits", static_cast<double>(s.splits));
  stage.count("flips", static_cast<double>(s.flips));
  stage.count("blocked_flips", static_cast<double>(s.blocked_flips));
  stage.count("unfold_flips", static_cast<double>(s.unfold_flips));
  stage.count("sector_misses", static_cast<double>(s.sector_misses));
  stage.count("fold_overs", static_cast<double>(folds));
  stage.count("missing_leaves", static_cast<double>(leaves - std::min<std::uint64_t>(leaves, out.vertices.size())));
  stage.count("bytes_per_vertex",
              static_cast<double>(m.position.capacity() * sizeof(replay::Float3) + m.node.capacity() * 4 +
                                  m.vertex_corner.capacity() * 4 + m.vertex.capacity() * 4 + m.opposite.capacity() * 4) /
                  static_cast<double>(std::max<std::size_t>(1, m.position.size())));
  return out;
}

}  // namespace crust
