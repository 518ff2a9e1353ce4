// Small components far from the surface removed (stray_components.hpp).
#include "crust/repair/stray_components.hpp"

#include <algorithm>
#include <span>

#include "mesh/half_edges.hpp"
#include "mesh/union_find.hpp"

namespace crust {

namespace {

/// Triangles joined through the edges they share: a flap hanging from the surface at one
/// vertex is a component of its own (the outliers a noisy scan keeps attach so).
UnionFind edge_components(const std::vector<Triangle>& triangles) {
  const std::vector<detail::HalfEdge> h = detail::sorted_half_edges(triangles);
  UnionFind sets(triangles.size());
  for (std::size_t i = 1; i < h.size(); ++i)
    if (h[i].key == h[i - 1].key) sets.unite(h[i].face, h[i - 1].face);
  return sets;
}

/// The median of the edge lengths of the triangles in `of` (every 16th for a big one: the
/// median is the same).
double median_edge(const std::vector<Triangle>& triangles, const std::vector<Vec3>& points,
                   std::span<const std::uint32_t> of) {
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
  // Per component (by its root triangle): its triangles, count[root] of them from
  // order[start[root]], and its vertices.
  const std::size_t nt = triangles.size();
  std::vector<std::uint32_t> root_of(nt), count(nt, 0), start(nt, 0), order(nt);
  for (std::uint32_t t = 0; t < nt; ++t) ++count[root_of[t] = sets.find(t)];
  for (std::size_t r = 1; r < nt; ++r) start[r] = start[r - 1] + count[r - 1];
  {
    std::vector<std::uint32_t> at = start;  // the next slot of each component
    for (std::uint32_t t = 0; t < nt; ++t) order[at[root_of[t]]++] = t;
  }
  const auto members = [&](std::uint32_t root) {
    return std::span<const std::uint32_t>(order).subspan(start[root], count[root]);
  };
  std::vector<std::size_t> vertices(nt, 0);
  std::vector<std::uint32_t> seen(vertex_count, ~std::uint32_t{0});
  std::size_t largest = 0;
  std::uint32_t largest_root = 0;
  for (std::uint32_t root = 0; root < nt; ++root) {
    if (members(root).empty()) continue;
    ++stats.components;
    for (const std::uint32_t t : members(root))
      for (const PointId v : triangles[t])
        if (seen[v] != root) seen[v] = root, ++vertices[root];
    if (vertices[root] > largest) largest = vertices[root], largest_root = root;
  }
  const double surface_edge = points && largest > 0 ? median_edge(triangles, *points, members(largest_root)) : 0;
  std::vector<std::uint8_t> removed(triangles.size(), 0);
  for (std::uint32_t root = 0; root < nt; ++root) {
    const std::size_t n = vertices[root];
    if (members(root).empty() || root == largest_root) continue;
    const bool stray = (n < max_vertices && largest >= 10 * n) ||
                       (points && 100 * n < largest && median_edge(triangles, *points, members(root)) > 8 * surface_edge);
    if (!stray) continue;
    ++stats.removed;
    for (const std::uint32_t t : members(root)) removed[t] = 1;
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
