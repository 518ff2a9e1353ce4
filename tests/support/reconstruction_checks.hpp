// Shared assertions on reconstruction results.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <filesystem>
#include <tuple>
#include <utility>
#include <vector>

#include "crust/pipeline/config.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/io/point_io.hpp"
#include "support/surfaces.hpp"

namespace crust::test {

/// Runs the pipeline in memory on synthetic points.
inline Mesh reconstruct(const std::vector<Vec3>& points, Report* report_out = nullptr, Config config = {}) {
  Report report;
  Mesh mesh = reconstruct_points(to_point_cloud(points), config, report, "synthetic");
  if (report_out) *report_out = report;
  return mesh;
}

/// Every vertex is exactly an input point, and every input point is a vertex.
inline void expect_interpolates_every_point(const Mesh& mesh, const std::vector<Vec3>& points) {
  ASSERT_EQ(mesh.vertices.size(), points.size()) << "every input point must be a vertex";
  ASSERT_EQ(mesh.vertex_input_index.size(), mesh.vertices.size());
  std::size_t off = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 p = mesh.vertices[v] + mesh.origin;
    const Vec3& q = points[mesh.vertex_input_index[v]];
    if (norm(p - q) > 1e-12 * (1 + norm(q))) ++off;
  }
  EXPECT_EQ(off, 0u) << "vertices not at their input point";
}

inline void expect_closed_oriented_manifold(const Topology& t, std::int64_t euler) {
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.degenerate_triangles, 0u);
  EXPECT_EQ(t.duplicate_triangles, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.euler_characteristic, euler);
}

/// One oriented manifold piece with `loops` boundary loops.
inline void expect_open_oriented_manifold(const Topology& t, std::size_t loops) {
  EXPECT_EQ(t.boundary_loops, loops);
  EXPECT_EQ(t.nonmanifold_edges + t.nonmanifold_vertices + t.inconsistent_edges + t.duplicate_triangles, 0u)
      << "non-manifold edges " << t.nonmanifold_edges << ", vertices " << t.nonmanifold_vertices
      << ", inconsistent edges " << t.inconsistent_edges << ", duplicate triangles " << t.duplicate_triangles;
  EXPECT_EQ(t.components, 1u);
}

/// The vertices stored in a mesh file (read as points: read_mesh recentres) are exactly
/// `points`, as a set, bit for bit.
inline void expect_file_vertices_are(const std::filesystem::path& file, std::vector<Vec3> points) {
  std::vector<Vec3> got = read_points(file).positions;
  const auto less = [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  std::sort(got.begin(), got.end(), less);
  std::sort(points.begin(), points.end(), less);
  EXPECT_EQ(got, points) << file << ": the vertices are not exactly the input points";
}

/// Triangles whose normal turns against the summed unit normals of their edge neighbours.
inline std::size_t count_fold_overs(const Mesh& mesh) {
  std::map<std::pair<PointId, PointId>, std::vector<std::size_t>> edge;
  std::vector<Vec3> n(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tr = mesh.triangles[t];
    n[t] = normalized(cross(mesh.vertices[tr[1]] - mesh.vertices[tr[0]], mesh.vertices[tr[2]] - mesh.vertices[tr[0]]));
    for (int k = 0; k < 3; ++k) edge[std::minmax(tr[k], tr[(k + 1) % 3])].push_back(t);
  }
  std::vector<Vec3> around(mesh.triangles.size(), Vec3{0, 0, 0});
  for (const auto& [e, ts] : edge)
    if (ts.size() == 2) {
      around[ts[0]] += n[ts[1]];
      around[ts[1]] += n[ts[0]];
    }
  std::size_t folds = 0;
  for (std::size_t t = 0; t < n.size(); ++t) folds += dot(n[t], around[t]) < 0 ? 1 : 0;
  return folds;
}

/// Largest distance of a triangle centroid (absolute coordinates) to the true surface.
template <class Distance>
double worst_centroid_distance(const Mesh& mesh, const Distance& distance) {
  double worst = 0;
  for (const Triangle& t : mesh.triangles)
    worst = std::max(worst, distance((mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0 + mesh.origin));
  return worst;
}

inline double longest_edge(const Mesh& mesh) {
  double worst = 0;
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, norm(mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]));
  return worst;
}

/// Every boundary edge's first vertex lies within `radius` of `centre` (absolute coordinates).
inline void expect_boundary_within(const Mesh& mesh, const Vec3& centre, double radius) {
  std::map<std::pair<PointId, PointId>, int> edges;
  for (const Triangle& tr : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(tr[k], tr[(k + 1) % 3])];
  for (const auto& [e, n] : edges) {
    if (n == 1) {
      EXPECT_LT(norm(mesh.vertices[e.first] + mesh.origin - centre), radius);
    }
  }
}

}  // namespace crust::test
