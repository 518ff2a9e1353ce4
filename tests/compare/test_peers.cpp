// The peer runners of tools/compare read the same point files as crust and write PLY: on a
// clean sphere Advancing Front and Scale-Space interpolate every point (Advancing Front with
// a closed manifold), Poisson approximates it with one; bad input fails with the file named.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "crust/mesh/inspect.hpp"
#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

#ifdef CRUST_COMPARE_DIR
std::filesystem::path peer(const std::string& name) { return std::filesystem::path(CRUST_COMPARE_DIR) / ("compare_" + name); }

struct PeerRun {
  test::CliResult result;
  Mesh mesh;
};

PeerRun run_peer(const std::string& name, const std::vector<Vec3>& points, const test::TempDir& dir) {
  test::write_xyz(dir / "in.xyz", points);
  PeerRun run;
  run.result = test::run_program(peer(name), {(dir / "in.xyz").string(), (dir / (name + ".ply")).string()});
  if (run.result.status == 0) run.mesh = read_mesh(dir / (name + ".ply"));
  return run;
}

TEST(ComparePeers, InterpolatingPeersCloseACleanSphereThroughEveryPoint) {
  const std::vector<Vec3> points = test::sphere_uniform(4000, 1.0, {50, -20, 7}, 21);
  for (const std::string name : {"afsr", "scale_space"}) {
    test::TempDir dir("peer_" + name);
    const PeerRun r = run_peer(name, points, dir);
    ASSERT_EQ(r.result.status, 0) << name << ": " << r.result.err;
    EXPECT_NE(r.result.out.find("\"method\": \"" + name + "\""), std::string::npos) << r.result.out;
    ASSERT_EQ(r.mesh.vertices.size(), points.size()) << name;  // the input points, in order
    double worst = 0;
    for (std::size_t v = 0; v < points.size(); ++v) worst = std::max(worst, norm(r.mesh.origin + r.mesh.vertices[v] - points[v]));
    EXPECT_LT(worst, 1e-5) << name << ": float32 PLY of the input points";
    const Topology t = analyze_topology(r.mesh);
    EXPECT_EQ(t.boundary_edges, 0u) << name;
    EXPECT_EQ(t.components, 1u) << name;
    // Advancing Front gives a closed manifold here; Scale-Space's default mesher (the alpha
    // shape's facets, as in CGAL's example) gives many facets from both sides: it is measured
    // as it is, not mended.
    if (name == "afsr") {
      test::expect_closed_oriented_manifold(t, 2);
    }
    if (name == "scale_space") {
      EXPECT_GT(t.duplicate_triangles, 0u);
    }
  }
}

TEST(ComparePeers, PoissonApproximatesTheSphereWithAClosedSurface) {
  test::TempDir dir("peer_poisson");
  const Vec3 centre{50, -20, 7};
  const PeerRun r = run_peer("poisson", test::sphere_uniform(4000, 1.0, centre, 22), dir);
  ASSERT_EQ(r.result.status, 0) << r.result.err;
  ASSERT_GT(r.mesh.vertices.size(), 100u);
  const Topology t = analyze_topology(r.mesh);
  test::expect_closed_oriented_manifold(t, 2);
  for (const Vec3& v : r.mesh.vertices) EXPECT_NEAR(norm(r.mesh.origin + v - centre), 1.0, 0.02);
}

TEST(ComparePeers, ABadInputFailsNamingTheFile) {
  test::TempDir dir("peer_bad");
  test::write_text(dir / "bad.xyz", "1 2 3\n4 five 6\n");
  for (const std::string name : {"afsr", "scale_space", "poisson"}) {
    const test::CliResult r = test::run_program(peer(name), {(dir / "bad.xyz").string(), (dir / "out.ply").string()});
    EXPECT_NE(r.status, 0) << name;
    EXPECT_NE(r.err.find("bad.xyz"), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply")) << name;
  }
}
#endif

}  // namespace
}  // namespace crust
