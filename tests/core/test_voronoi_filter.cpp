// The Voronoi filter test (4.4, Fig. 8.4) and circumcentres, on hand-built configurations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "crust/core/voronoi.hpp"
#include "crust/core/voronoi_filter.hpp"

namespace crust {
namespace {

constexpr double kTheta = 22.5 * std::numbers::pi / 180.0;

TEST(VoronoiFilter, EdgeCrossingTheTangentPlaneIsMarked) {
  const Vec3 p{}, n{0, 0, 1};
  EXPECT_TRUE(edge_crosses_band(p, n, {0.1, 0, 2}, {0.1, 0, -2}, kTheta));  // pierces the surface
  EXPECT_TRUE(edge_crosses_band(p, n, {1, 0, 0.1}, {1, 0, 0.2}, kTheta));   // lies in the band
}

TEST(VoronoiFilter, EdgeAlongTheNormalIsNotMarked) {
  const Vec3 p{}, n{0, 0, 1};
  EXPECT_FALSE(edge_crosses_band(p, n, {0.1, 0, 2}, {0.1, 0, 5}, kTheta));    // both above
  EXPECT_FALSE(edge_crosses_band(p, n, {0, 0.1, -2}, {0.1, 0, -5}, kTheta));  // both below
}

TEST(VoronoiFilter, BandEdgesAreInclusiveAtTheta) {
  const Vec3 p{}, n{0, 0, 1};
  // One endpoint at exactly 90 - theta + 1 degree from n: inside the band.
  const double inside = (90.0 - 22.5 + 1.0) * std::numbers::pi / 180.0;
  const double outside = (90.0 - 22.5 - 1.0) * std::numbers::pi / 180.0;
  const Vec3 a{std::sin(inside), 0, std::cos(inside)}, b{std::sin(outside), 0, std::cos(outside)};
  EXPECT_TRUE(edge_crosses_band(p, n, a, Vec3{0, 0, 3}, kTheta));
  EXPECT_FALSE(edge_crosses_band(p, n, b, Vec3{0, 0, 3}, kTheta));
  EXPECT_FALSE(edge_crosses_band(p, n, b, Vec3{0, 0, 3}, 0.0));
}

TEST(VoronoiFilter, NormalSignDoesNotMatter) {
  const Vec3 p{}, w1{0.3, 0, 1}, w2{0.3, 0.2, 0.05};
  for (const Vec3& n : {Vec3{0, 0, 1}, Vec3{0, 0, -1}})
    EXPECT_TRUE(edge_crosses_band(p, n, w1, w2, kTheta));
}

TEST(VoronoiFilter, HullFaceUsesTheOneSidedTest) {
  const Vec3 p{0, 0, 0}, outward{0, 0, 1};
  // The cell's circumcentre lies below the hull face: the ray to infinity crosses the surface.
  EXPECT_TRUE(ray_crosses_band(p, {0, 0, 1}, {0, 0.1, -1}, outward, kTheta));
  EXPECT_TRUE(ray_crosses_band(p, {0, 0, -1}, {0, 0.1, -1}, outward, kTheta)) << "normal sign is irrelevant";
  // A circumcentre far above p with the normal along the ray: the ray never reaches the band.
  EXPECT_FALSE(ray_crosses_band(p, {0, 0, 1}, {0, 0.1, 3}, outward, kTheta));
}

TEST(Circumcentre, RegularTetrahedronIsEquidistant) {
  const Vec3 a{1, 1, 1}, b{1, -1, -1}, c{-1, 1, -1}, d{-1, -1, 1};
  int level = -1;
  const Vec3 cc = robust_circumcentre(a, b, c, d, &level);
  EXPECT_EQ(level, 0);
  EXPECT_NEAR(norm(cc), 0.0, 1e-15);
}

TEST(Circumcentre, NearlyFlatTetrahedronIsComputedExactly) {
  // Four almost cocircular points nearly in the plane z = 0: the circumcentre is far away
  // along z, where plain double arithmetic loses every digit.
  const double h = 1e-13;
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{-1, 0, 0}, d{0, -1, h};
  int level = -1;
  const Vec3 cc = robust_circumcentre(a, b, c, d, &level);
  EXPECT_EQ(level, 2);
  const double r = norm(cc - a);
  for (const Vec3& v : {b, c, d}) EXPECT_NEAR(norm(cc - v) / r, 1.0, 1e-12);
}

TEST(Circumcentre, ModeratelyFlatTetrahedronUsesLongDouble) {
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{-1, 0, 0}, d{0.1, -0.9, 1e-7};
  int level = -1;
  const Vec3 cc = robust_circumcentre(a, b, c, d, &level);
  EXPECT_EQ(level, 1);
  const double r = norm(cc - a);
  for (const Vec3& v : {b, c, d}) EXPECT_NEAR(norm(cc - v) / r, 1.0, 1e-9);
}

}  // namespace
}  // namespace crust
