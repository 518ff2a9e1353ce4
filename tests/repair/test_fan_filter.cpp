// Triangle-fan filtering (9.1) on the fan configurations of Figs. 9.3-9.5.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "crust/repair/fan_filter.hpp"

namespace crust {
namespace {

// Point 0 at the origin with normal +z; ring points at the given angles (degrees) at radius 1.
struct Fan {
  std::vector<Vec3> points{{0, 0, 0}};
  std::vector<Vec3> normals{{0, 0, 1}};
  std::vector<Triangle> triangles;
  PointId ring(double degrees, double z = 0) {
    const double a = degrees * std::numbers::pi / 180.0;
    points.push_back({std::cos(a), std::sin(a), z});
    normals.push_back({0, 0, 1});
    return static_cast<PointId>(points.size() - 1);
  }
  // A fan of triangles around 0 through consecutive ring points.
  void strip(const std::vector<PointId>& ids) {
    for (std::size_t i = 0; i + 1 < ids.size(); ++i) triangles.push_back({0, ids[i], ids[i + 1]});
  }
};

TEST(FanFilter, FullFanIsAccepted) {
  Fan f;
  std::vector<PointId> ids;
  for (int k = 0; k < 6; ++k) ids.push_back(f.ring(60.0 * k));
  ids.push_back(ids.front());
  f.strip(ids);
  const auto before = f.triangles;
  const FanFilterStats s = fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(f.triangles, before);
  EXPECT_EQ(s.extra_triangles_removed + s.overlap_triangles_removed + s.subfan_triangles_removed, 0u);
}

TEST(FanFilter, SingleTriangleIsAccepted) {
  Fan f;
  f.strip({f.ring(0), f.ring(60)});
  fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(f.triangles.size(), 1u);
}

TEST(FanFilter, FullFanWithASeparateTriangleLosesTheSeparateOne) {  // Fig. 9.4a
  Fan f;
  std::vector<PointId> ids;
  for (int k = 0; k < 6; ++k) ids.push_back(f.ring(60.0 * k));
  ids.push_back(ids.front());
  f.strip(ids);
  const Triangle flying{0, f.ring(20, 0.8), f.ring(50, 0.9)};  // shares only point 0
  f.triangles.push_back(flying);
  const FanFilterStats s = fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(s.extra_triangles_removed, 1u);
  ASSERT_EQ(f.triangles.size(), 6u);
  for (const Triangle& t : f.triangles) EXPECT_NE(t, flying);
}

TEST(FanFilter, LoneSubfanBelowTwoPiStays) {  // Fig. 9.5a
  Fan f;
  f.strip({f.ring(0), f.ring(70), f.ring(140), f.ring(210)});
  fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(f.triangles.size(), 3u);
}

TEST(FanFilter, LoneSubfanAboveTwoPiIsTrimmedFromAnEnd) {  // Fig. 9.5b
  Fan f;
  // Seven 65-degree triangles: 455 degrees in projection, the last ones overlap the first.
  std::vector<PointId> ids;
  for (int k = 0; k <= 7; ++k) ids.push_back(f.ring(65.0 * k, 0.01 * k));
  f.strip(ids);
  const FanFilterStats s = fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(s.overlap_triangles_removed, 2u) << "455 -> 390 -> 325 degrees";
  EXPECT_EQ(f.triangles.size(), 5u);
}

TEST(FanFilter, OfSeveralSubfansTheLargestAngleSumStays) {  // Fig. 9.5c
  Fan f;
  f.strip({f.ring(0), f.ring(45), f.ring(90)});      // 90 degrees
  f.strip({f.ring(150), f.ring(200), f.ring(300)});  // 150 degrees
  const FanFilterStats s = fan_filter(f.points, f.normals, f.triangles);
  EXPECT_EQ(s.subfan_triangles_removed, 2u);
  ASSERT_EQ(f.triangles.size(), 2u);
  for (const Triangle& t : f.triangles) EXPECT_GE(t[1], 4u) << "the 150-degree subfan stays";
}

}  // namespace
}  // namespace crust
