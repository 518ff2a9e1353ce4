// Turns closed components with negative volume inside out, so closed surfaces face outwards.
#include <numeric>

#include "crust/manifold_extraction.hpp"
#include "edge_adjacency.hpp"

namespace crust {
namespace {

FaceId find_root(std::vector<FaceId>& parent, FaceId x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

std::size_t orient_closed_components_outward(const std::vector<Vec3>& points, std::vector<Triangle>& triangles) {
  const detail::EdgeAdjacency adj = detail::build_edge_adjacency(triangles);
  std::vector<FaceId> parent(triangles.size());
  std::iota(parent.begin(), parent.end(), FaceId{0});
  std::vector<std::uint8_t> open(triangles.size(), 0);
  for (std::size_t e = 0; e < adj.edge_count(); ++e) {
    const std::size_t n = adj.offsets[e + 1] - adj.offsets[e];
    for (std::size_t k = adj.offsets[e] + 1; k < adj.offsets[e + 1]; ++k)
      parent[find_root(parent, adj.tris[k])] = find_root(parent, adj.tris[adj.offsets[e]]);
    if (n != 2)
      for (std::size_t k = adj.offsets[e]; k < adj.offsets[e + 1]; ++k) open[adj.tris[k]] = 1;
  }
  std::vector<double> volume(triangles.size(), 0.0);
  std::vector<std::uint8_t> component_open(triangles.size(), 0);
  for (FaceId t = 0; t < triangles.size(); ++t) {
    const FaceId r = find_root(parent, t);
    const auto& tr = triangles[t];
    volume[r] += dot(points[tr[0]], cross(points[tr[1]], points[tr[2]])) / 6.0;
    component_open[r] |= open[t];
  }
  std::size_t flipped = 0;
  for (FaceId t = 0; t < triangles.size(); ++t) {
    const FaceId r = find_root(parent, t);
    if (component_open[r] || volume[r] >= 0) continue;
    std::swap(triangles[t][1], triangles[t][2]);
    flipped += r == t;
  }
  return flipped;
}

}  // namespace crust
