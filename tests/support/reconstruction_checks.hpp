// Shared assertions on reconstruction results.
#pragma once

#include <gtest/gtest.h>

#include "crust/config.hpp"
#include "crust/mesh_topology.hpp"
#include "crust/pipeline.hpp"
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

}  // namespace crust::test
