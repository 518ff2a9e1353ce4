// CRUST and mesh repair on CGAL's example scans (Debian package libcgal-demo): the recorded
// counts of holes may only go down.
#include <gtest/gtest.h>

#include "crust/mesh/mesh_topology.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/io/point_io.hpp"
#include "support/test_data.hpp"

namespace crust::test {
namespace {

struct ScanCase {
  const char* file;
  std::size_t max_boundary_loops;
  std::size_t max_boundary_edges;
};

void PrintTo(const ScanCase& c, std::ostream* os) { *os << c.file; }

class RealScan : public ::testing::TestWithParam<ScanCase> {};

TEST_P(RealScan, OneManifoldComponentThroughEveryPoint) {
  const ScanCase c = GetParam();
  const auto path = cgal_data_file(c.file);
  if (!path) GTEST_SKIP() << "libcgal-demo data not installed";
  const PointCloud cloud = read_points(*path);
  Report report;
  const Mesh mesh = reconstruct_points(cloud, Config{}, report, path->string());
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.duplicate_triangles, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(mesh.vertices.size(), cloud.positions.size()) << "every scanned point is a vertex";
  EXPECT_LE(t.boundary_loops, c.max_boundary_loops);
  EXPECT_LE(t.boundary_edges, c.max_boundary_edges);
  if (t.boundary_loops == 0) {
    EXPECT_EQ(t.boundary_edges, 0u);
    EXPECT_GT(signed_volume(mesh), 0.0) << "closed scans face outwards";
  }
  std::cout << c.file << ": " << t.triangles << " triangles, " << t.boundary_loops << " holes ("
            << t.boundary_edges << " boundary edges), genus-like chi " << t.euler_characteristic << "\n";
}

// Measured 2026-12-12 with the defaults: bunny00, kitten, knot closed. fandisk's sharp edges
// leave 21 holes (108 boundary edges) after the CRUST core; after repair one triangle hole
// stays (its ear folds more than the overlap limit allows).
INSTANTIATE_TEST_SUITE_P(CgalData, RealScan,
                         ::testing::Values(ScanCase{"data/meshes/bunny00.off", 0, 0},
                                           ScanCase{"data/points_3/kitten.xyz", 0, 0},
                                           ScanCase{"data/meshes/knot.off", 0, 0},
                                           ScanCase{"data/meshes/fandisk.off", 1, 3}),
                         [](const auto& info) {
                           std::string name = std::filesystem::path(info.param.file).stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace crust::test
