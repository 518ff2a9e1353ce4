// Manifold extraction with a priority queue (thesis 8.6).
#include "crust/core/manifold_extraction.hpp"

#include <algorithm>
#include <chrono>
#include <spdlog/spdlog.h>
#include <cmath>
#include <numbers>
#include <optional>
#include <tbb/parallel_for.h>

#include "crust/mesh/pinched_vertices.hpp"
#include "crust/util/progress.hpp"
#include "crust/core/voronoi.hpp"
#include "bucket_queue.hpp"
#include "edge_adjacency.hpp"

namespace crust {
namespace {

using detail::BucketQueue;
using detail::EdgeAdjacency;

enum : std::uint8_t { kFree = 0, kManifold = 1 };

Vec3 raw_normal(const std::vector<Vec3>& p, const Triangle& t) {
  return cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
}
bool traverses(const Triangle& t, PointId u, PointId v) {
  return (t[0] == u && t[1] == v) || (t[1] == u && t[2] == v) || (t[2] == u && t[0] == v);
}
PointId apex(const Triangle& t, PointId u, PointId v) {
  for (PointId x : t)
    if (x != u && x != v) return x;
  return kNone;
}

struct Choice {
  FaceId face = kNone;
  Triangle oriented{};
  bool deferred = false;  // a valid choice exists but its apex would pinch a vertex now
};

class Extractor {
 public:
  Extractor(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const PrimarySurface& s,
            const Tetrahedra& tets, const CrustParams& params)
      : points_(points), normals_(normals), surface_(s), tets_(tets), params_(params), candidates_(vertex_triangles(s.triangles, points.size())),
        edges_(detail::build_edge_adjacency(s.triangles, candidates_)),
        oriented(s.triangles.size()), state(s.triangles.size(), kFree), edge_count(edges_.edge_count(), 0),
        edge_first(edges_.edge_count(), kNone), used(points.size(), 0),
        unit(s.triangles.size()), cos_max(std::cos(params.max_normal_angle_deg * std::numbers::pi / 180.0)),
        comp(s.triangles.size(), 0) {
    tbb::parallel_for(std::size_t{0}, s.triangles.size(), [&](std::size_t t) {
      const Vec3 n = normalized(raw_normal(points_, surface_.triangles[t]));
      unit[t] = {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
    });
  }

  std::vector<Triangle> run(ExtractionStats& stats, Progress* progress) {
    progress_ = progress;
    if (progress) progress->set_total(2 * points_.size());  // about two triangles per point
    for (int pass = 0; pass < 2; ++pass)  // pass 0: strict start triangles, pass 1: relaxed
      for (PointId p = 0; p < points_.size(); ++p) {
        if (used[p]) continue;
        const FaceId start = find_start(p, pass == 0);
        if (start == kNone) continue;
        ++stats.start_triangles;
        accept(start, oriented_by_normals(surface_.triangles[start]), kNone);
        grow(stats);
      }
    for (PointId p = 0; p < points_.size(); ++p) stats.unused_points += !used[p];
    if (params_.orient_outward) stats.flipped_components = orient_closed_components();
    std::vector<Triangle> triangles;
    triangles.reserve(accepted.size());
    for (const FaceId s : accepted) triangles.push_back(oriented[s]);
    return triangles;
  }

  /// Apex points of the pinches: the only points that can end with several fans.
  const std::vector<PointId>& pinch_points() const { return pinched; }

 private:
  const std::vector<Vec3>& points_;
  const std::vector<Vec3>& normals_;
  const PrimarySurface& surface_;
  const Tetrahedra& tets_;
  const CrustParams& params_;
  Progress* progress_ = nullptr;
  VertexTriangles candidates_;  // candidate triangles of each point
  EdgeAdjacency edges_;
  std::vector<Triangle> oriented;
  std::vector<std::uint8_t> state;
  std::vector<std::uint8_t> edge_count;
  std::vector<FaceId> edge_first;
  std::vector<std::uint8_t> used;
  std::vector<std::array<float, 3>> unit;  // unit normal of each candidate as listed in surface_
  double cos_max;
  BucketQueue queue;
  std::vector<std::pair<FaceId, int>> deferred;
  std::vector<FaceId> accepted;     // extracted candidates, in order
  std::vector<std::uint32_t> comp;  // component label of each extracted candidate
  std::vector<std::uint32_t> comp_parent;
  std::vector<PointId> pinched;
  mutable std::vector<std::pair<FaceId, Triangle>> options_;

  std::size_t edge_degree(std::uint32_t e) const { return edges_.offsets[e + 1] - edges_.offsets[e]; }

  FaceId find_start(PointId p, bool strict) const {
    for (const FaceId t : candidates_.of(p)) {
      if (state[t] != kFree) continue;
      bool ok = true;
      for (int j = 0; j < 3 && ok; ++j) {
        const std::uint32_t e = edges_.tri_edges[t][j];
        ok = !used[surface_.triangles[t][j]] && edge_count[e] == 0 && (!strict || edge_degree(e) == 2);
      }
      if (ok) return t;
    }
    return kNone;
  }

  Triangle oriented_by_normals(Triangle t) const {
    const Vec3 n = normals_[t[0]] + normals_[t[1]] + normals_[t[2]];
    if (dot(raw_normal(points_, t), n) < 0) std::swap(t[1], t[2]);
    return t;
  }

  // An edge (a,b) of a new triangle `tri` may join the manifold when no manifold triangle
  // uses it yet, or exactly one does and traverses it the other way.
  bool edge_accepts(std::uint32_t e, const Triangle& tri) const {
    if (edge_count[e] == 0) return true;
    if (edge_count[e] >= 2) return false;
    const auto [a, b] = edges_.edge_ends[e];
    return traverses(tri, a, b) != traverses(oriented[edge_first[e]], a, b);
  }

  bool valid(FaceId s, const Triangle& ts, std::uint32_t via) const {
    if (state[s] != kFree) return false;
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t e = edges_.tri_edges[s][j];
      if (e != via && !edge_accepts(e, ts)) return false;
    }
    return true;
  }

  // Unit normal of candidate s in the orientation `ts` (cached per candidate).
  Vec3 normal_of(FaceId s, const Triangle& ts) const {
    const auto& n = unit[s];
    const double sign = traverses(surface_.triangles[s], ts[0], ts[1]) ? 1.0 : -1.0;
    return {sign * n[0], sign * n[1], sign * n[2]};
  }
  double cos_angle(FaceId a, const Triangle& ta, FaceId b, const Triangle& tb) const {
    return dot(normal_of(a, ta), normal_of(b, tb));
  }

  std::optional<FaceId> walk_first_tetrahedron(FaceId t, PointId u, PointId v, std::uint32_t e,
                                               const std::vector<std::pair<FaceId, Triangle>>& options) const {
    const Triangle& ot = oriented[t];
    const CellId c0 = surface_.cell[t];
    const int i0 = surface_.opposite[t];
    const bool front = dot(raw_normal(points_, ot), points_[tets_.vertices[c0][i0]] - points_[u]) > 0;
    CellId cur = front ? c0 : tets_.neighbours[c0][i0];
    PointId w = apex(ot, u, v);
    for (int step = 0; step < 512 && cur != kNone; ++step) {
      PointId x = kNone;
      int iw = -1;
      for (int i = 0; i < 4; ++i) {
        const PointId q = tets_.vertices[cur][i];
        if (q == w) iw = i;
        else if (q != u && q != v) x = q;
      }
      if (x == kNone || iw < 0) return std::nullopt;
      for (std::size_t k = edges_.offsets[e]; k < edges_.offsets[e + 1]; ++k) {
        const FaceId s = edges_.tris[k];
        if (apex(surface_.triangles[s], u, v) != x) continue;
        if (s == t) return std::nullopt;  // walked all the way round
        for (const auto& o : options)
          if (o.first == s) return s;
      }
      cur = tets_.neighbours[cur][iw];
      w = x;
    }
    return std::nullopt;
  }

  Choice choose(FaceId t, int j) const {
    const std::uint32_t e = edges_.tri_edges[t][j];
    auto [u, v] = edges_.edge_ends[e];
    if (!traverses(oriented[t], u, v)) std::swap(u, v);  // t runs u -> v, the next runs v -> u
    auto& options = options_;  // reused: choose() runs once per growth step
    options.clear();
    for (std::size_t k = edges_.offsets[e]; k < edges_.offsets[e + 1]; ++k) {
      const FaceId s = edges_.tris[k];
      if (s == t || state[s] != kFree) continue;
      const Triangle ts{v, u, apex(surface_.triangles[s], u, v)};
      if (cos_angle(t, oriented[t], s, ts) < cos_max || !valid(s, ts, e)) continue;
      options.emplace_back(s, ts);
    }
    if (options.empty()) return {};
    std::size_t best = 0;
    if (params_.extraction_rule == ExtractionRule::smallest_angle) {
      for (std::size_t i = 1; i < options.size(); ++i)
        if (cos_angle(t, oriented[t], options[i].first, options[i].second) >
            cos_angle(t, oriented[t], options[best].first, options[best].second))
          best = i;
    } else {
      std::optional<FaceId> walked;
      if (params_.extraction_rule == ExtractionRule::first_tetrahedron) walked = walk_first_tetrahedron(t, u, v, e, options);
      const Vec3 pu = points_[u], pv = points_[v];  // (clang 14 cannot capture structured bindings)
      const auto length = [&](const Triangle& ts) { return norm(points_[ts[2]] - pu) + norm(points_[ts[2]] - pv); };
      for (std::size_t i = 0; i < options.size(); ++i) {
        if (walked) {
          if (options[i].first == *walked) best = i;
        } else if (length(options[i].second) < length(options[best].second)) {
          best = i;
        }
      }
    }
    Choice c{options[best].first, options[best].second, false};
    c.deferred = !apex_connects(c.face, c.oriented);
    return c;
  }

  // The apex of a new triangle may join a used point only through one of the point's
  // boundary edges; otherwise the point would carry two separate fans.
  bool apex_connects(FaceId s, const Triangle& ts) const {
    const PointId x = ts[2];
    if (!used[x]) return true;
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t e = edges_.tri_edges[s][j];
      const auto [a, b] = edges_.edge_ends[e];
      if ((a == x || b == x) && edge_count[e] == 1) return true;
    }
    return false;
  }

  std::uint32_t find_comp(std::uint32_t c) {
    while (comp_parent[c] != c) c = comp_parent[c] = comp_parent[comp_parent[c]];
    return c;
  }

  void accept(FaceId s, const Triangle& ts, FaceId from) {
    state[s] = kManifold;
    oriented[s] = ts;
    std::uint32_t c;
    if (from == kNone) {
      c = static_cast<std::uint32_t>(comp_parent.size());
      comp_parent.push_back(c);
    } else {
      c = find_comp(comp[from]);
    }
    comp[s] = c;
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t e = edges_.tri_edges[s][j];
      if (edge_count[e]++ == 0) edge_first[e] = s;
      else comp_parent[find_comp(comp[edge_first[e]])] = find_comp(c);  // two regions meet
      used[ts[j]] = 1;
    }
    accepted.push_back(s);
    if (progress_) progress_->advance();
    queue.push(from == kNone ? 0.0 : 1.0 - cos_angle(from, oriented[from], s, ts), s);
  }

  void drain() {
    while (!queue.empty()) {
      const FaceId t = queue.pop();
      for (int j = 0; j < 3; ++j) extend(t, j);
    }
  }

  // Closed components (no edge with a single triangle) with negative signed volume are
  // turned inside out. Returns how many were.
  std::size_t orient_closed_components() {
    std::vector<std::uint8_t> open(comp_parent.size(), 0);
    std::vector<double> volume(comp_parent.size(), 0.0);
    for (std::size_t e = 0; e < edges_.edge_count(); ++e)
      if (edge_count[e] == 1) open[find_comp(comp[edge_first[e]])] = 1;
    for (const FaceId s : accepted) {
      const Triangle& t = oriented[s];
      volume[find_comp(comp[s])] += dot(points_[t[0]], cross(points_[t[1]], points_[t[2]]));
    }
    std::size_t flipped = 0;
    for (std::uint32_t c = 0; c < comp_parent.size(); ++c) flipped += find_comp(c) == c && !open[c] && volume[c] < 0;
    for (const FaceId s : accepted) {
      const std::uint32_t c = find_comp(comp[s]);
      if (!open[c] && volume[c] < 0) std::swap(oriented[s][1], oriented[s][2]);
    }
    return flipped;
  }

  // Tries to continue the manifold over edge j of t. A choice whose apex would pinch a
  // used point is deferred unless `allow_pinch`.
  bool extend(FaceId t, int j, bool allow_pinch = false) {
    if (edge_count[edges_.tri_edges[t][j]] != 1) return false;
    const Choice c = choose(t, j);
    if (c.face == kNone) return false;
    if (c.deferred && !allow_pinch) {
      deferred.emplace_back(t, j);
      return false;
    }
    accept(c.face, c.oriented, t);
    return true;
  }

  // Drains the queue; then retries the deferred edges, and when none of them can proceed
  // without pinching, lets one pinch (where two fronts meet) so that growth goes on and
  // closes the wedge between them.
  void grow(ExtractionStats& stats) {
    drain();
    while (!deferred.empty()) {
      bool progress = false;
      auto pending = std::move(deferred);
      deferred.clear();
      for (const auto& [t, j] : pending) {
        ++stats.deferred_retries;
        if (extend(t, j)) progress = true, drain();
      }
      if (progress) continue;
      // Every pending edge that still cannot proceed may pinch now, one after another, each
      // growth drained before the next (pinching one and retrying all the others strictly
      // made this quadratic in the deferred edges: minutes on noisy scans). An edge whose
      // front an earlier pinch has closed is skipped by extend().
      deferred.clear();
      for (const auto& [t, j] : pending)
        if (extend(t, j, true)) {
          progress = true;
          ++stats.pinches;
          pinched.push_back(oriented[accepted.back()][2]);
          drain();
        }
      if (!progress) break;
    }
    deferred.clear();
  }
};

}  // namespace

PrimarySurface primary_surface(const Tetrahedra& tets, const FaceMarks& marks) {
  PrimarySurface s;
  for (CellId c = 0; c < tets.size(); ++c)
    for (int i = 0; i < 4; ++i) {
      const CellId d = tets.neighbours[c][i];
      if (!(marks[c] >> i & 1u) || (d != kNone && d < c)) continue;
      s.triangles.push_back(cell_face(tets, c, i));
      s.cell.push_back(c);
      s.opposite.push_back(static_cast<std::uint8_t>(i));
    }
  return s;
}

std::vector<Triangle> extract_manifold(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                       const PrimarySurface& surface, const Tetrahedra& tets,
                                       const CrustParams& params, ExtractionStats* stats, Progress* progress) {
  ExtractionStats local;
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* what) {
    const auto now = std::chrono::steady_clock::now();
    spdlog::debug("[manifold_extraction] {}: {:.3f} s", what, std::chrono::duration<double>(now - t0).count());
    t0 = now;
  };
  Extractor extractor(points, normals, surface, tets, params);
  lap("adjacency");
  std::vector<Triangle> triangles = extractor.run(local, progress);
  lap("growth and orientation");
  local.pinched_triangles_removed = remove_pinched_fans(triangles, points.size(), &extractor.pinch_points());
  lap("pinched fans");
  if (local.pinched_triangles_removed) {
    std::vector<std::uint8_t> used(points.size(), 0);
    for (const Triangle& t : triangles)
      for (PointId p : t) used[p] = 1;
    local.unused_points = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  }
  if (stats) *stats = local;
  return triangles;
}

}  // namespace crust
