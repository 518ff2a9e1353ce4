// Small components far from the surface removed (stray_components.hpp).
#include "crust/repair/stray_components.hpp"

#include <algorithm>
#include <tuple>

#include "mesh/union_find.hpp"

namespace crust {

namespace {

/// Triangles joined through the edges they share: a flap hanging from the surface at one
/// vertex is a component of its own (the outliers a noisy scan keeps attach so).
UnionFind edge_components(const std::vector<Triangle>& triangles) {
  std::vector<std::tuple<PointId, PointId, std::uint32_t>> edges;
  edges.reserve(3 * triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const PointId a = triangles[t][i], b = triangles[t][(i + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b), t);
    }
  std::sort(edges.begin(), edges.end());
  UnionFind sets(triangles.size());
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (std::get<0>(edges[i]) == std::get<0>(edges[i - 1]) && std::get<1>(edges[i]) == std::get<1>(edges[i - 1]))
      sets.unite(std::get<2>(edges[i]), std::get<2>(edges[i - 1]));
  return sets;
}

/// The median of the edge lengths of the triangles in `of` (every 16th for a big one: the
/// median is the same).
double median_edge(const std::vector<Triangle>& triangles, const std::vector<Vec3>& points,
                   const std::vector<std::uint32_t>& of) {
  std::vector<double> len;
  const std::size_t step = of.size() > 4096 ? 16 : 1;
  for (std::size_t k = 0; k < of.size(); k += step)
    for (int i = 0; i < 3; ++i) len.push_back(norm(points[triangles[of[k]][i]] - points[triangles[of[k]][(i + 1) % 3]]));
  if (len.empty()) return 0;
  std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
  return len[len.size() / 2];
}

}  // namespace

StrayComponentStats remove_stray_components(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                            std::size_t max_vertices, std::vector<PointId>* stray_vertices,
                                            const std::vector<Vec3>* points) {
  StrayComponentStats stats;
  UnionFind sets = edge_components(triangles);
  // Per component (by its root triangle): its triangles and its vertices.
  std::vector<std::vector<std::uint32_t>> members(triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t) members[sets.find(t)].push_back(t);
  std::vector<std::size_t> vertices(triangles.size(), 0);
  std::vector<std::uint32_t> seen(vertex_count, ~std::uint32_t{0});
  std::size_t largest = 0;
  std::uint32_t largest_root = 0;
  for (std::uint32_t root = 0; root < triangles.size(); ++root) {
    if (members[root].empty()) continue;
    ++stats.components;
    for (const std::uint32_t t : members[root])
      for (const PointId v : triangles[t])
        if (seen[v] != root) seen[v] = root, ++vertices[root];
    if (vertices[root] > largest) largest = vertices[root], largest_root = root;
  }
  const double surface_edge = points && largest > 0 ? median_edge(triangles, *points, members[largest_root]) : 0;
  std::vector<std::uint8_t> removed(triangles.size(), 0);
  for (std::uint32_t root = 0; root < triangles.size(); ++root) {
    const std::size_t n = vertices[root];
    if (members[root].empty() || root == largest_root) continue;
    const bool stray = (n < max_vertices && largest >= 10 * n) ||
                       (points && 100 * n < largest && median_edge(triangles, *points, members[root]) > 8 * surface_edge);
    if (!stray) continue;
    ++stats.removed;
    for (const std::uint32_t t : members[root]) removed[t] = 1;
  }
  // A removed component's vertex is stray unless a kept triangle still uses it.
  std::vector<std::uint8_t> kept(vertex_count, 0), dropped(vertex_count, 0);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (const PointId v : triangles[t]) (removed[t] ? dropped : kept)[v] = 1;
  for (PointId v = 0; v < vertex_count; ++v) {
    if (!dropped[v] || kept[v]) continue;
    ++stats.vertices;
    if (stray_vertices) stray_vertices->push_back(v);
  }
  std::size_t out = 0;
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    if (!removed[t]) triangles[out++] = triangles[t];
  stats.triangles = triangles.size() - out;
  triangles.resize(out);
  return stats;
}

}  // namespace crust
