// The stage list is the one place stages are named: the report of a run follows it.
#include <gtest/gtest.h>

#include <set>

#include "crust/pipeline/pipeline.hpp"
#include "crust/pipeline/stages.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

std::size_t position_of(const std::string& name) {
  const auto list = stages();
  for (std::size_t i = 0; i < list.size(); ++i)
    if (list[i].name == name) return i;
  return list.size();
}

TEST(Stages, EachIdIsItsPlaceInTheListAndEachNameIsUnique) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < stages().size(); ++i) {
    const StageInfo& s = stages()[i];
    EXPECT_EQ(static_cast<std::size_t>(s.id), i) << s.name;
    EXPECT_EQ(&stage_info(s.id), &s);
    EXPECT_TRUE(names.insert(s.name).second) << "twice: " << s.name;
    EXPECT_FALSE(s.description.empty()) << s.name;
  }
  const std::string json = stages_as_json(Config{});
  for (const StageInfo& s : stages()) EXPECT_NE(json.find("\"" + std::string(s.name) + "\""), std::string::npos);
}

TEST(Stages, AReconstructionRecordsItsStagesInTheListsOrderAndOnlyThoseSwitchedOn) {
  Config config;
  config.crust.prefilter = false;
  config.repair.boundary_filter = false;
  Report report;
  const std::vector<Vec3> points = test::sphere_uniform(3000, 1.0, {}, 5);
  reconstruct_points(test::to_point_cloud(points), config, report, "sphere");
  ASSERT_FALSE(report.stages.empty());
  std::size_t last = 0;
  for (const StageRecord& r : report.stages) {
    const std::size_t at = position_of(r.name);
    ASSERT_LT(at, stages().size()) << r.name << " is not in the list";
    EXPECT_GE(at, last) << r.name << " out of the list's order";
    EXPECT_TRUE(stages()[at].enabled(config)) << r.name << " ran though switched off";
    last = at;
  }
  EXPECT_EQ(report.stage("prefilter"), nullptr);
  EXPECT_EQ(report.stage("boundary_filter"), nullptr);
  EXPECT_NE(report.stage("manifold_extraction"), nullptr);
  EXPECT_FALSE(stage_info(StageId::prefilter).enabled(config));
  EXPECT_TRUE(stage_info(StageId::prefilter).enabled(Config{}));
}

}  // namespace
}  // namespace crust
