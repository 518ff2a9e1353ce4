// Every input point accounted for: the report's summary says, of the points in the file,
// how many are vertices and why each of the others is not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "pipeline/run_stages.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

double summary(const Report& report, const std::string& key) {
  for (const auto& [k, v] : report.summary)
    if (k == key) return v;
  ADD_FAILURE() << "no summary key " << key;
  return -1;
}

/// A sphere with 3 non-finite rows, 50 exact duplicates and a stray cluster far outside.
std::vector<Vec3> messy_sphere() {
  std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 31);
  for (std::size_t i = 0; i < 50; ++i) points.push_back(points[i * 37]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  points.push_back({nan, 0, 0});
  points.push_back({0, nan, 0});
  points.push_back({0, 0, std::numeric_limits<double>::infinity()});
  for (int i = 0; i < 6; ++i) points.push_back({3.0 + 0.01 * i, 3.0, 3.0 + 0.004 * i * i});
  return points;
}

void expect_every_point_accounted_for(const Report& report, const Mesh& mesh, double in_file) {
  EXPECT_EQ(summary(report, "points_in_file"), in_file);
  EXPECT_EQ(summary(report, "vertices"), static_cast<double>(mesh.vertices.size()));
  const double reasons = summary(report, "not_vertex_nonfinite") + summary(report, "not_vertex_outlier") +
                         summary(report, "not_vertex_duplicate") + summary(report, "not_vertex_stray") +
                         summary(report, "not_vertex_not_placed") + summary(report, "not_vertex_decimated");
  EXPECT_EQ(static_cast<double>(mesh.vertices.size()) + reasons, in_file);
  EXPECT_EQ(summary(report, "not_vertex_unaccounted"), 0.0);
  EXPECT_EQ(summary(report, "not_vertex_nonfinite"), 3.0);
  if (report.stage("decimate") && !report.stage("replay")) return;  // a preview: most were merged
  // The stray cluster: removed as outliers or as a stray component, or (after decimation, its
  // reduced point with no triangle and no mesh vertex within reach) not placed.
  EXPECT_GE(summary(report, "not_vertex_outlier") + summary(report, "not_vertex_stray") +
                summary(report, "not_vertex_not_placed"),
            6.0);
}

TEST(PointAccounting, EveryPointIsAVertexOrHasAReason) {
  test::TempDir dir("accounting");
  const std::vector<Vec3> points = messy_sphere();
  test::write_xyz(dir / "in.xyz", points);
  Report report;
  reconstruct_file(dir / "in.xyz", dir / "out.ply", Config{}, report);
  expect_every_point_accounted_for(report, read_mesh(dir / "out.ply"), static_cast<double>(points.size()));
  EXPECT_EQ(summary(report, "not_vertex_duplicate"), 50.0);
  // The work directory's peak is measured, and within what the free-space check assumes.
  EXPECT_GT(summary(report, "workdir_peak_bytes"), 0.0);
  EXPECT_LE(summary(report, "workdir_bytes_per_point"), kWorkBytesPerPoint);
  EXPECT_NEAR(summary(report, "workdir_bytes_per_point") * static_cast<double>(points.size()),
              summary(report, "workdir_peak_bytes"), 1.0);
}

TEST(PointAccounting, AfterDecimationAndReplayToo) {
  test::TempDir dir("accounting_decimated");
  const std::vector<Vec3> points = messy_sphere();
  test::write_xyz(dir / "in.xyz", points);
  Config config;
  config.decimate.target_points = 4000;
  Report report;
  reconstruct_file(dir / "in.xyz", dir / "out.ply", config, report);
  ASSERT_NE(report.stage("replay"), nullptr);
  expect_every_point_accounted_for(report, read_mesh(dir / "out.ply"), static_cast<double>(points.size()));
  // A preview without the replay: the rest were merged by the decimation.
  config.decimate.replay = false;
  Report preview;
  reconstruct_file(dir / "in.xyz", dir / "preview.ply", config, preview);
  expect_every_point_accounted_for(preview, read_mesh(dir / "preview.ply"), static_cast<double>(points.size()));
  EXPECT_GT(summary(preview, "not_vertex_decimated"), 10000.0);
  EXPECT_LE(summary(report, "workdir_bytes_per_point"), kWorkBytesPerPoint) << "with the merge graph";
}

}  // namespace
}  // namespace crust
