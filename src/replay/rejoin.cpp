#include "replay/rejoin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace crust::replay {

namespace {

/// Mesh vertices (those with a corner) by cell of a uniform grid, for the nearest one to a point.
class VertexCells {
 public:
  VertexCells(const CornerMesh& m, double cell) : m_(m), cell_(cell) {
    for (std::uint32_t v = 0; v < m.vertices(); ++v)
      if (m.vertex_corner[v] != kNoCorner) add(v);
  }
  void add(std::uint32_t v) { cells_[key(cell_of(m_.pos(v)))].push_back(v); }
  /// The nearest vertex within `rings` cells of p (kNoVertex when none), and its distance.
  std::pair<std::uint32_t, double> nearest(const Vec3& p, int rings) const {
    const std::array<std::int64_t, 3> c = cell_of(p);
    std::uint32_t best = kNoVertex;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::int64_t dz = -rings; dz <= rings; ++dz)
      for (std::int64_t dy = -rings; dy <= rings; ++dy)
        for (std::int64_t dx = -rings; dx <= rings; ++dx) {
          const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (const std::uint32_t v : it->second) {
            const double d = norm(m_.pos(v) - p);
            if (d < best_d || (d == best_d && v < best)) best = v, best_d = d;
          }
        }
    return {best, best_d};
  }

 private:
  std::array<std::int64_t, 3> cell_of(const Vec3& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x / cell_)), static_cast<std::int64_t>(std::floor(p.y / cell_)),
            static_cast<std::int64_t>(std::floor(p.z / cell_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    const auto part = [](std::int64_t x) { return static_cast<std::uint64_t>(x + (1 << 20)) & 0x1fffffu; };
    return part(c[0]) | part(c[1]) << 21 | part(c[2]) << 42;
  }

  const CornerMesh& m_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

Vec3 node_position(const CornerMesh& m, CompactNodeId n) {
  const GraphNode& g = m.nodes[n.value];
  return {g.x, g.y, g.z};
}

}  // namespace

RejoinResult rejoin(CornerMesh& m, const std::vector<CompactNodeId>& missing, double reach, SplitStats& stats) {
  RejoinResult result;
  if (missing.empty() || !(reach > 0)) {
    result.not_placed = missing.size();
    return result;
  }
  const int rings = 2;
  VertexCells cells(m, reach / rings);
  // Nearest first: the distance to the mesh as it was; a node joined makes a vertex for later ones.
  std::vector<std::pair<double, CompactNodeId>> order;
  order.reserve(missing.size());
  for (const CompactNodeId n : missing) order.emplace_back(cells.nearest(node_position(m, n), rings).second, n);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second.value < b.second.value);
  });
  VertexSplitter splitter(m);
  for (const auto& [distance, n] : order) {
    const Vec3 p = node_position(m, n);
    const auto [u, d] = cells.nearest(p, rings);
    if (u == kNoVertex || !(d > 0) || d > reach) {
      ++result.not_placed;
      continue;
    }
    const auto w = static_cast<std::uint32_t>(m.vertices());
    const auto t = static_cast<std::uint32_t>(m.triangles());
    m.node.push_back(kNoNode);
    m.vertex_corner.push_back(kNoCorner);
    m.vertex.resize(m.vertex.size() + 6, kNoVertex);
    m.opposite.resize(m.opposite.size() + 6, kNoCorner);
    splitter.split(u, m.node[u], n, w, t);
    if (m.vertex_corner[w] == kNoCorner) {
      // Not inserted (its sibling's star was empty after all): the slot stays a hole.
      m.node[w] = kNoNode;
      ++result.not_placed;
      continue;
    }
    cells.add(w);
    ++result.joined;
  }
  stats += splitter.stats();
  return result;
}

}  // namespace crust::replay
