// Small components far from the surface removed (stray_components.hpp).
#include "crust/repair/stray_components.hpp"

#include <algorithm>

#include "mesh/union_find.hpp"

namespace crust {

namespace {

/// Per component root: the median length of its triangles' edges (0 for other vertices), for
/// the components `wanted` says (of the largest, every 16th triangle's: the median is the same).
template <class Wanted>
std::vector<double> median_edges(const std::vector<Triangle>& triangles, const std::vector<Vec3>& points,
                                 UnionFind& sets, std::size_t vertex_count, std::uint32_t largest_root,
                                 const Wanted& wanted) {
  std::vector<std::pair<std::uint32_t, double>> edges;  // (root, length)
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const Triangle& t = triangles[k];
    const std::uint32_t root = sets.find(t[0]);
    if (root == largest_root ? k % 16 != 0 : !wanted(root)) continue;
    for (int i = 0; i < 3; ++i) edges.emplace_back(root, norm(points[t[i]] - points[t[(i + 1) % 3]]));
  }
  std::sort(edges.begin(), edges.end());
  std::vector<double> median(vertex_count, 0);
  for (std::size_t first = 0; first < edges.size();) {
    std::size_t last = first;
    while (last < edges.size() && edges[last].first == edges[first].first) ++last;
    median[edges[first].first] = edges[first + (last - first) / 2].second;
    first = last;
  }
  return median;
}

}  // namespace

StrayComponentStats remove_stray_components(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                            std::size_t max_vertices, std::vector<PointId>* stray_vertices,
                                            const std::vector<Vec3>* points) {
  StrayComponentStats stats;
  UnionFind sets(vertex_count);
  std::vector<bool> used(vertex_count, false);
  for (const Triangle& t : triangles) {
    sets.unite(t[0], t[1]);
    sets.unite(t[0], t[2]);
    for (const PointId v : t) used[v] = true;
  }
  std::vector<std::uint32_t> size(vertex_count, 0);
  for (std::uint32_t v = 0; v < vertex_count; ++v)
    if (used[v]) ++size[sets.find(v)];
  std::size_t largest = 0;
  std::uint32_t largest_root = 0;
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    if (!used[v] || !sets.is_root(v)) continue;
    ++stats.components;
    if (size[v] > largest) largest = size[v], largest_root = v;
  }
  const auto small = [&](std::uint32_t root) { return 100 * std::size_t{size[root]} < largest; };
  const std::vector<double> median =
      points ? median_edges(triangles, *points, sets, vertex_count, largest_root, small) : std::vector<double>{};
  const auto stray = [&](PointId v) {
    const std::uint32_t root = sets.find(v);
    const std::size_t n = size[root];
    if (n < max_vertices && largest >= 10 * n) return true;
    return points && small(root) && median[root] > 8 * median[largest_root];
  };
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    if (!used[v] || !stray(v)) continue;
    ++stats.vertices;
    if (sets.is_root(v)) ++stats.removed;
    if (stray_vertices) stray_vertices->push_back(v);
  }
  const auto end = std::remove_if(triangles.begin(), triangles.end(), [&](const Triangle& t) { return stray(t[0]); });
  stats.triangles = static_cast<std::size_t>(triangles.end() - end);
  triangles.erase(end, triangles.end());
  return stats;
}

}  // namespace crust
