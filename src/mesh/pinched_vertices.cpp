// Keeps one fan per vertex.
#include "crust/pinched_vertices.hpp"

#include <algorithm>

namespace crust {
namespace {

// Fan label of each triangle around one vertex v: triangles sharing an edge through v
// (a second common vertex) belong to the same fan.
std::vector<int> fan_labels(const std::vector<Triangle>& tris, const std::vector<FaceId>& around, PointId v) {
  std::vector<int> label(around.size());
  for (std::size_t i = 0; i < around.size(); ++i) label[i] = static_cast<int>(i);
  const auto find = [&](int x) {
    while (label[x] != x) x = label[x] = label[label[x]];
    return x;
  };
  for (std::size_t i = 0; i < around.size(); ++i)
    for (std::size_t j = i + 1; j < around.size(); ++j) {
      bool share = false;
      for (PointId a : tris[around[i]])
        for (PointId b : tris[around[j]]) share |= a == b && a != v;
      if (share) label[find(static_cast<int>(i))] = find(static_cast<int>(j));
    }
  for (std::size_t i = 0; i < around.size(); ++i) label[i] = find(static_cast<int>(i));
  return label;
}

}  // namespace

std::size_t remove_pinched_fans(std::vector<Triangle>& triangles, std::size_t vertex_count) {
  std::size_t removed_total = 0;
  for (int round = 0; round < 64; ++round) {
    std::vector<std::vector<FaceId>> around(vertex_count);
    for (FaceId t = 0; t < triangles.size(); ++t)
      for (PointId p : triangles[t]) around[p].push_back(t);
    std::vector<std::uint8_t> remove(triangles.size(), 0);
    std::size_t removed = 0;
    for (PointId v = 0; v < vertex_count; ++v) {
      if (around[v].size() < 2) continue;
      const std::vector<int> label = fan_labels(triangles, around[v], v);
      std::vector<int> size(label.size(), 0);
      for (int l : label) ++size[l];
      const int keep = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
      for (std::size_t i = 0; i < label.size(); ++i)
        if (label[i] != keep && !remove[around[v][i]]) remove[around[v][i]] = 1, ++removed;
    }
    if (removed == 0) break;
    std::size_t out = 0;
    for (FaceId t = 0; t < triangles.size(); ++t)
      if (!remove[t]) triangles[out++] = triangles[t];
    triangles.resize(out);
    removed_total += removed;
  }
  return removed_total;
}

}  // namespace crust
