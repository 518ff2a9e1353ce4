// Small components far from the surface removed (stray_components.hpp).
#include "crust/repair/stray_components.hpp"

#include <algorithm>

#include "mesh/union_find.hpp"

namespace crust {

StrayComponentStats remove_stray_components(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                            std::size_t max_vertices, std::vector<PointId>* stray_vertices) {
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
  for (std::uint32_t v = 0; v < vertex_count; ++v) {
    if (!used[v] || !sets.is_root(v)) continue;
    ++stats.components;
    largest = std::max<std::size_t>(largest, size[v]);
  }
  const auto stray = [&](PointId v) {
    const std::size_t n = size[sets.find(v)];
    return n < max_vertices && largest >= 10 * n;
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
