// Poles (8.3) and average normals (8.4) on hand-built Voronoi cells.
#include <gtest/gtest.h>

#include "crust/core/poles.hpp"

namespace crust {
namespace {

TEST(Poles, PositivePoleIsTheFarthestVoronoiVertex) {
  const Vec3 p{0, 0, 0};
  const std::vector<Vec3> vv{{0.1, 0, 1}, {0, 0.2, 3}, {0.3, 0, -2}, {1, 1, 0.5}};
  const Poles poles = find_poles(p, vv, {});
  EXPECT_FALSE(poles.positive_at_infinity);
  EXPECT_EQ(poles.positive, (Vec3{0, 0.2, 3}));
  ASSERT_TRUE(poles.has_negative);
  EXPECT_EQ(poles.negative, (Vec3{0.3, 0, -2})) << "farthest vertex on the other side of p's plane";
}

TEST(Poles, NoNegativePoleWhenEveryVertexIsOnOneSide) {
  const std::vector<Vec3> vv{{0, 0, 1}, {0, 0.5, 2}};
  EXPECT_FALSE(find_poles({}, vv, {}).has_negative);
}

TEST(Poles, HullPointHasItsPositivePoleAtInfinityOutwards) {
  const std::vector<Vec3> vv{{0, 0, -5}, {0.2, 0, -1}};
  const Poles poles = find_poles({}, vv, {0, 0, 2.0});
  EXPECT_TRUE(poles.positive_at_infinity);
  EXPECT_EQ(poles.positive, (Vec3{0, 0, 1}));
  ASSERT_TRUE(poles.has_negative);
  EXPECT_EQ(poles.negative, (Vec3{0, 0, -5}));
}

TEST(AverageNormals, SumsTheVerticesOfThePolesHalfSpaceWeightedByLength) {
  const Vec3 p{1, 1, 1};
  // Positive pole straight up; two more vertices in its half-space, tilted both ways; one
  // vertex below (ignored).
  const std::vector<Vec3> vv{p + Vec3{0, 0, 6}, p + Vec3{1, 0, 1}, p + Vec3{-3, 0, 3}, p + Vec3{2, 0, -1}};
  const Poles poles = find_poles(p, vv, {});
  ASSERT_EQ(poles.positive, (Vec3{0, 0, 6}));
  const Vec3 n = average_normal(p, vv, poles);
  const Vec3 expected = normalized(Vec3{0, 0, 6} + Vec3{1, 0, 1} + Vec3{-3, 0, 3});
  EXPECT_NEAR(norm(n - expected), 0.0, 1e-12);
}

TEST(AverageNormals, CorrectsATiltedPoleOnASymmetricCell) {
  // A cell elongated along z whose farthest vertex is tilted: the average is closer to z.
  const Vec3 p{};
  const std::vector<Vec3> vv{{0.8, 0, 4}, {-0.5, 0, 3.9}, {0, 0.5, 3.9}, {0, -0.5, 3.9}, {0, 0, -3}};
  const Poles poles = find_poles(p, vv, {});
  const Vec3 z{0, 0, 1};
  EXPECT_LT(angle_between(average_normal(p, vv, poles), z), angle_between(poles.positive, z));
}

TEST(AverageNormals, HullPointUsesTheDirectionAtInfinity) {
  const std::vector<Vec3> vv{{0, 1, 1}, {0, -1, -3}};
  const Poles poles = find_poles({}, vv, {1, 0, 0});
  EXPECT_EQ(average_normal({}, vv, poles), (Vec3{1, 0, 0}));
}

}  // namespace
}  // namespace crust
