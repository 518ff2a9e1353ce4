// Progress reaches the algorithms as a parameter: they count into the caller's object, and
// the pipeline's stage timer begins and ends stages on the report's.
#include <gtest/gtest.h>

#include "crust/core/delaunay.hpp"
#include "crust/core/poles.hpp"
#include "crust/core/voronoi.hpp"
#include "crust/core/voronoi_filter.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/pipeline/stages.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

TEST(Progress, TheCoreStagesCountTheirWorkIntoTheGivenObject) {
  const std::vector<Vec3> points = test::sphere_uniform(2000, 1.0, {}, 3);
  const Tetrahedra tets = delaunay_tetrahedralize(points, DelaunayMode::sequential, 1);
  Progress progress;
  progress.begin("circumcentres");
  const std::vector<Vec3> centres = circumcentres(points, tets, nullptr, &progress);
  Progress::Snapshot s = progress.snapshot();
  EXPECT_EQ(s.stage, "circumcentres");
  EXPECT_EQ(s.total, tets.size());
  EXPECT_EQ(s.done, tets.size());

  progress.begin("normals");
  const PointCells incidence = incident_cells(points.size(), tets);
  const std::vector<Vec3> normals = estimate_normals(points, tets, centres, incidence, NormalMethod::average, &progress);
  s = progress.snapshot();
  EXPECT_EQ(s.total, points.size());
  EXPECT_EQ(s.done, points.size());

  // Without a Progress the same work gives the same result.
  EXPECT_EQ(circumcentres(points, tets), centres);
  EXPECT_EQ(estimate_normals(points, tets, centres, incidence, NormalMethod::average), normals);
}

TEST(Progress, AStageTimerBeginsAndEndsItsStageOnTheReportsProgress) {
  Progress progress;
  Report report;
  report.progress = &progress;
  {
    StageTimer stage(report, StageId::delaunay);
    EXPECT_EQ(progress.snapshot().stage, "delaunay");
  }
  EXPECT_EQ(progress.snapshot().stage, "") << "ended";
  ASSERT_EQ(report.stages.size(), 1u);
  EXPECT_EQ(report.stages[0].name, "delaunay") << "the name from the stage list";
  Report unobserved;  // no progress: stages are still recorded
  { StageTimer stage(unobserved, StageId::write); }
  EXPECT_EQ(unobserved.stages.size(), 1u);
}

}  // namespace
}  // namespace crust
