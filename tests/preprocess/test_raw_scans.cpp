// The defaults on real raw scans from ../shared/data (skipped when the folder is absent): the
// bunny's merged range scans become one surface; translation back on a real RGB-D frame adds
// no fold and no non-manifold edge.
#include <gtest/gtest.h>

#include <string>

#include "crust/pipeline/config.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/mesh/mesh_queries.hpp"
#include "crust/replay/replay.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

TEST(RawScans, TheBunnysMergedRangeScansBecomeOneSurfaceWithTheDefaults) {
  const auto scans = test::shared_data_unzipped("stanford_bunny/bunny_scans_merged.xyz");
  if (!scans) GTEST_SKIP() << "../shared/data not found";
  test::TempDir dir("raw_bunny");
  Report report;
  reconstruct_file(*scans, dir / "out.ply", Config{}, report);
  const Mesh mesh = read_mesh(dir / "out.ply");
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(report.count("analyse", "noisy"), 1.0) << "misaligned layers and noise are measured as such";
  EXPECT_LE(t.boundary_loops, 8u) << "the bunny has 5 real holes (without the defaults: 1,689 loops)";
  EXPECT_LE(t.components, 2u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  const double points = report.count("grid", "points");
  EXPECT_GE(static_cast<double>(mesh.vertices.size()) + report.count("outliers", "removed"), 0.995 * points)
      << "every point a vertex or reported as an outlier";
}

TEST(RawScans, TranslationBackOnARealFrameAddsNoFoldAndNoNonManifoldEdge) {
  const auto frame = test::shared_data_unzipped("single_view/kinect_frame_20121214T142255.ply");
  if (!frame) GTEST_SKIP() << "../shared/data not found";
  test::TempDir dir("raw_frame");
  Config config;
  config.denoise.translate_back = true;
  Report report;
  reconstruct_file(*frame, dir / "out.ply", config, report);
  const Mesh mesh = read_mesh(dir / "out.ply");
  EXPECT_EQ(analyze_topology(mesh).nonmanifold_edges, 0u);
  EXPECT_GT(report.count("translate_back", "fold_overs"), 0.0) << "moving back folds triangles on a real frame";
  EXPECT_LE(static_cast<double>(fold_over_triangles(mesh).size()),
            report.count("translate_back", "fold_overs_reconstructed"))
      << "no more fold-overs than the reconstruction of the denoised points had";
}

TEST(RawScans, TheRealFramesHaveNoNonManifoldEdgeOrVertexWithTheDefaults) {
  // issue 37: two non-manifold edges each, and a pinched vertex, before the last check
  for (const char* name : {"single_view/kinect_frame_20121214T142255.ply",
                           "single_view/table_scene_mug_stereo_textured.ply"}) {
    const auto frame = test::shared_data_unzipped(name);
    if (!frame) GTEST_SKIP() << "../shared/data not found";
    test::TempDir dir("raw_frame_manifold");
    Report report;
    reconstruct_file(*frame, dir / "out.ply", Config{}, report);
    const Topology t = analyze_topology(read_mesh(dir / "out.ply"));
    EXPECT_EQ(t.nonmanifold_edges, 0u) << name;
    EXPECT_EQ(t.nonmanifold_vertices, 0u) << name;
    double unaccounted = -1;
    for (const auto& [key, value] : report.summary)
      if (key == "not_vertex_unaccounted") unaccounted = value;
    EXPECT_EQ(unaccounted, 0.0)
        << name << ": every point a vertex or counted, a split vertex counted once";
  }
}

}  // namespace
}  // namespace crust
