// Turns closed components with negative volume inside out.
#include "crust/mesh_orientation.hpp"

#include <numeric>

#include "crust/vertex_triangles.hpp"

namespace crust {
namespace {

FaceId find_root(std::vector<FaceId>& parent, FaceId x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

std::size_t orient_closed_components_outward(const std::vector<Vec3>& points, std::vector<Triangle>& triangles) {
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  std::vector<FaceId> parent(triangles.size());
  std::iota(parent.begin(), parent.end(), FaceId{0});
  std::vector<std::uint8_t> open(triangles.size(), 0);
  for (FaceId t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const PointId a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      int sharing = 0;
      for (FaceId s : vt.of(a)) {
        if (s == t) continue;
        const Triangle& o = triangles[s];
        if (o[0] != b && o[1] != b && o[2] != b) continue;
        ++sharing;
        parent[find_root(parent, s)] = find_root(parent, t);
      }
      if (sharing != 1) open[t] = 1;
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
