// Triangle-fan filtering (thesis 9.1).
#include "crust/repair/fan_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "crust/util/progress.hpp"
#include "crust/mesh/vertex_triangles.hpp"
#include "remove_marked.hpp"

namespace crust {
namespace {

// The graph of one point's fan: node i is triangle around[i]; links join triangles that
// share an edge through the point.
struct FanGraph {
  std::vector<FaceId> around;
  std::vector<std::vector<int>> links;
  std::vector<std::uint8_t> alive;  // still in the fan

  int degree(int i) const {
    int d = 0;
    for (int j : links[i]) d += alive[j];
    return d;
  }
  // Connected components of the live nodes; returns the label of each node (-1 = dead).
  std::vector<int> components(int& count) const {
    std::vector<int> label(around.size(), -1);
    count = 0;
    for (std::size_t s = 0; s < around.size(); ++s) {
      if (!alive[s] || label[s] >= 0) continue;
      std::vector<int> todo{static_cast<int>(s)};
      label[s] = count;
      while (!todo.empty()) {
        const int i = todo.back();
        todo.pop_back();
        for (int j : links[i])
          if (alive[j] && label[j] < 0) label[j] = count, todo.push_back(j);
      }
      ++count;
    }
    return label;
  }
};

FanGraph fan_graph(const std::vector<Triangle>& tris, const VertexTriangles& vt, const std::vector<std::uint8_t>& removed,
                   PointId p) {
  FanGraph g;
  for (const FaceId t : vt.of(p))
    if (!removed[t]) g.around.push_back(t);
  g.links.resize(g.around.size());
  g.alive.assign(g.around.size(), 1);
  for (std::size_t i = 0; i < g.around.size(); ++i)
    for (std::size_t j = i + 1; j < g.around.size(); ++j) {
      bool share = false;
      for (PointId a : tris[g.around[i]])
        for (PointId b : tris[g.around[j]]) share |= a == b && a != p;
      if (share) g.links[i].push_back(static_cast<int>(j)), g.links[j].push_back(static_cast<int>(i));
    }
  return g;
}

// Angle at p of triangle t projected onto the plane through p with normal n.
double projected_angle(const std::vector<Vec3>& points, const Triangle& t, PointId p, const Vec3& n) {
  Vec3 e[2];
  int k = 0;
  for (PointId q : t)
    if (q != p) {
      const Vec3 d = points[q] - points[p];
      e[k++] = d - n * dot(d, n);
    }
  return angle_between(e[0], e[1]);
}

class FanFilter {
 public:
  FanFilter(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, const std::vector<Triangle>& tris)
      : points_(points), normals_(normals), tris_(tris), vt_(vertex_triangles(tris, points.size())),
        removed_(tris.size(), 0) {}

  const std::vector<std::uint8_t>& run(FanFilterStats& stats, Progress* progress) {
    if (progress) progress->set_total(points_.size());
    for (PointId p = 0; p < points_.size(); ++p) {
      filter_point(p, stats);
      if ((p & 4095) == 4095 && progress) progress->advance(4096);
    }
    return removed_;
  }

 private:
  const std::vector<Vec3>& points_;
  const std::vector<Vec3>& normals_;
  const std::vector<Triangle>& tris_;
  VertexTriangles vt_;
  std::vector<std::uint8_t> removed_;
  std::vector<FaceId> scratch_;

  void drop(FanGraph& g, int i, std::size_t& counter) {
    g.alive[i] = 0;
    removed_[g.around[i]] = 1;
    ++counter;
  }

  // The common case, checked without building the graph: every edge at p has exactly two
  // live triangles and walking across them from one triangle comes back after all of them.
  bool is_full_fan(PointId p) {
    auto& around = scratch_;
    around.clear();
    for (const FaceId t : vt_.of(p))
      if (!removed_[t]) around.push_back(t);
    const std::size_t k = around.size();
    if (k < 3) return false;
    const auto next_across = [&](FaceId from, PointId w) {
      FaceId found = kNone;
      int seen = 0;
      for (const FaceId t : around) {
        if (t == from) continue;
        const Triangle& o = tris_[t];
        if (o[0] == w || o[1] == w || o[2] == w) found = t, ++seen;
      }
      return seen == 1 ? found : kNone;
    };
    FaceId cur = around[0];
    PointId w = kNone;
    for (PointId q : tris_[cur]) if (q != p) { w = q; break; }
    for (std::size_t steps = 1;; ++steps) {
      const FaceId nxt = next_across(cur, w);
      if (nxt == kNone) return false;
      if (nxt == around[0]) return steps == k;
      if (steps > k) return false;
      PointId other = kNone;
      for (PointId q : tris_[nxt]) if (q != p && q != w) other = q;
      cur = nxt;
      w = other;
    }
  }

  void filter_point(PointId p, FanFilterStats& stats) {
    if (is_full_fan(p)) return;
    FanGraph g = fan_graph(tris_, vt_, removed_, p);
    if (g.around.size() <= 1) return;  // nothing, or a single triangle
    // The 2-core: what remains after peeling nodes of degree <= 1 holds the cycles.
    std::vector<std::uint8_t> core(g.alive);
    for (bool peeled = true; peeled;) {
      peeled = false;
      for (std::size_t i = 0; i < g.around.size(); ++i) {
        if (!core[i]) continue;
        int d = 0;
        for (int j : g.links[i]) d += core[j];
        if (d <= 1) core[i] = 0, peeled = true;
      }
    }
    if (std::count(core.begin(), core.end(), 1) >= 3) {
      keep_one_cycle(g, core, stats);
    } else {
      keep_one_subfan(g, p, stats);
    }
  }

  // A cycle exists: the triangles off the largest cyclic component go (Fig. 9.4).
  void keep_one_cycle(FanGraph& g, const std::vector<std::uint8_t>& core, FanFilterStats& stats) {
    FanGraph c = g;
    c.alive = core;
    int count = 0;
    const std::vector<int> label = c.components(count);
    std::vector<int> size(count, 0);
    for (int l : label)
      if (l >= 0) ++size[l];
    const int keep = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
    for (std::size_t i = 0; i < g.around.size(); ++i)
      if (label[i] != keep) drop(g, static_cast<int>(i), stats.extra_triangles_removed);
  }

  // Only subfans (Fig. 9.5): keep the one with the largest projected angle sum, and trim it
  // from one end while its angles sum to more than 2 pi.
  void keep_one_subfan(FanGraph& g, PointId p, FanFilterStats& stats) {
    const Vec3& n = normals_[p];
    std::vector<double> angle(g.around.size());
    for (std::size_t i = 0; i < g.around.size(); ++i) angle[i] = projected_angle(points_, tris_[g.around[i]], p, n);
    int count = 0;
    const std::vector<int> label = g.components(count);
    std::vector<double> sum(count, 0.0);
    for (std::size_t i = 0; i < g.around.size(); ++i) sum[label[i]] += angle[i];
    const int keep = static_cast<int>(std::max_element(sum.begin(), sum.end()) - sum.begin());
    for (std::size_t i = 0; i < g.around.size(); ++i)
      if (label[i] != keep) drop(g, static_cast<int>(i), stats.subfan_triangles_removed);
    double total = sum[keep];
    while (total >= 2 * std::numbers::pi) {
      const int end = worst_end(g, p);
      if (end < 0) break;
      total -= angle[end];
      drop(g, end, stats.overlap_triangles_removed);
    }
  }

  // Of the subfan's end triangles (degree <= 1), the one whose normal is farthest from the
  // point's normal.
  int worst_end(const FanGraph& g, PointId p) const {
    int best = -1;
    double best_cos = 2;
    for (std::size_t i = 0; i < g.around.size(); ++i) {
      if (!g.alive[i] || g.degree(static_cast<int>(i)) > 1) continue;
      const Triangle& t = tris_[g.around[i]];
      const Vec3 nt = normalized(cross(points_[t[1]] - points_[t[0]], points_[t[2]] - points_[t[0]]));
      const double c = std::abs(dot(nt, normals_[p]));
      if (c < best_cos) best_cos = c, best = static_cast<int>(i);
    }
    return best;
  }
};

}  // namespace

FanFilterStats fan_filter(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                          std::vector<Triangle>& triangles, Progress* progress) {
  FanFilterStats stats;
  const std::vector<std::uint8_t> removed = FanFilter(points, normals, triangles).run(stats, progress);
  detail::remove_marked(triangles, removed);
  return stats;
}

}  // namespace crust
