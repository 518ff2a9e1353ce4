#include "support/surfaces.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

#include "support/test_data.hpp"

namespace crust::test {
namespace {

constexpr double kTol = 1e-12;

double fraction(const std::vector<Vec3>& points, const std::function<bool(const Vec3&)>& pred) {
  std::size_t k = 0;
  for (const Vec3& p : points) k += pred(p);
  return static_cast<double>(k) / static_cast<double>(points.size());
}

/// Simpson's rule on [lo, hi] with m (even) intervals.
double integrate(const std::function<double(double)>& f, double lo, double hi, int m = 2000) {
  const double h = (hi - lo) / m;
  double s = f(lo) + f(hi);
  for (int i = 1; i < m; ++i) s += f(lo + i * h) * (i % 2 ? 4 : 2);
  return s * h / 3;
}

TEST(Surfaces, SphereUniformIsOnTheSphere) {
  const Vec3 centre{3, -2, 1};
  const auto points = sphere_uniform(5000, 2.5, centre, 7);
  ASSERT_EQ(points.size(), 5000u);
  for (const Vec3& p : points) ASSERT_LE(distance_to_sphere(p, centre, 2.5), kTol * 2.5);
}

TEST(Surfaces, SphereUniformIsBalanced) {
  const auto points = sphere_uniform(40000, 1.0, {}, 3);
  EXPECT_NEAR(fraction(points, [](const Vec3& p) { return p.z > 0; }), 0.5, 0.012);
  EXPECT_NEAR(fraction(points, [](const Vec3& p) { return p.x > 0.5; }), 0.25, 0.012);
}

TEST(Surfaces, SamplersAreDeterministicPerSeed) {
  EXPECT_EQ(sphere_uniform(100, 1, {}, 5), sphere_uniform(100, 1, {}, 5));
  EXPECT_NE(sphere_uniform(100, 1, {}, 5), sphere_uniform(100, 1, {}, 6));
  EXPECT_EQ(sphere_nonuniform(100, 1, 5), sphere_nonuniform(100, 1, 5));
  EXPECT_NE(sphere_nonuniform(100, 1, 5), sphere_nonuniform(100, 1, 6));
  EXPECT_EQ(ellipsoid(100, 1, 2, 3, 5), ellipsoid(100, 1, 2, 3, 5));
  EXPECT_NE(ellipsoid(100, 1, 2, 3, 5), ellipsoid(100, 1, 2, 3, 6));
  EXPECT_EQ(torus(100, 2, 0.5, 5), torus(100, 2, 0.5, 5));
  EXPECT_NE(torus(100, 2, 0.5, 5), torus(100, 2, 0.5, 6));
  EXPECT_EQ(sphere_fibonacci(100, 2), sphere_fibonacci(100, 2));
}

TEST(Surfaces, SphereFibonacci) {
  const auto points = sphere_fibonacci(1000, 3.0);
  ASSERT_EQ(points.size(), 1000u);
  for (const Vec3& p : points) ASSERT_LE(distance_to_sphere(p, {}, 3.0), kTol * 3.0);
  EXPECT_NEAR(fraction(points, [](const Vec3& p) { return p.z > 0; }), 0.5, 1e-9);
  EXPECT_TRUE(sphere_fibonacci(0).empty());
  EXPECT_EQ(sphere_fibonacci(1).size(), 1u);
}

TEST(Surfaces, SphereNonuniformFollowsItsDensity) {
  const auto points = sphere_nonuniform(40000, 1.5, 11);
  ASSERT_EQ(points.size(), 40000u);
  for (const Vec3& p : points) ASSERT_LE(distance_to_sphere(p, {}, 1.5), kTol * 1.5);
  // z is uniform on a sphere, the density 1 + 7 (1 + z) / 2 puts 6.25 / 9 of it above z = 0.
  EXPECT_NEAR(fraction(points, [](const Vec3& p) { return p.z > 0; }), 6.25 / 9, 0.012);
  // Still dense near the sparse pole: the cap z < -0.9 holds about 0.56 % of the points.
  EXPECT_GT(fraction(points, [](const Vec3& p) { return p.z < -0.9 * 1.5; }), 0.003);
}

TEST(Surfaces, EllipsoidIsOnTheSurface) {
  const auto points = ellipsoid(5000, 1.0, 2.0, 3.0, 2);
  ASSERT_EQ(points.size(), 5000u);
  for (const Vec3& p : points) ASSERT_LE(std::abs(ellipsoid_residual(p, 1, 2, 3)), kTol);
}

TEST(Surfaces, EllipsoidIsUniformByArea) {
  // Prolate spheroid a = b = 1, c = 3: area element 2 pi sin t sqrt(cos^2 t + 9 sin^2 t) dt
  // for the point (sin t cos u, sin t sin u, 3 cos t).
  const auto area = [](double t) { return std::sin(t) * std::hypot(std::cos(t), 3 * std::sin(t)); };
  const double cap = integrate(area, 0, std::numbers::pi / 3) / integrate(area, 0, std::numbers::pi);
  const auto points = ellipsoid(40000, 1, 1, 3, 9);
  EXPECT_NEAR(fraction(points, [](const Vec3& p) { return p.z > 1.5; }), cap, 0.012);
}

TEST(Surfaces, TorusIsOnTheSurfaceAndUniformByArea) {
  const double R = 2.0, r = 0.5;
  const auto points = torus(40000, R, r, 4);
  ASSERT_EQ(points.size(), 40000u);
  for (const Vec3& p : points) ASSERT_LE(distance_to_torus(p, R, r), kTol * (R + r));
  // The outer half (cos v > 0) has area share (pi R + 2 r) / (2 pi R).
  const double outer = (std::numbers::pi * R + 2 * r) / (2 * std::numbers::pi * R);
  EXPECT_NEAR(fraction(points, [R](const Vec3& p) { return std::hypot(p.x, p.y) > R; }), outer,
              0.012);
}

TEST(Surfaces, DistanceHelpers) {
  EXPECT_DOUBLE_EQ(distance_to_sphere({0, 0, 3}, {0, 0, 1}, 1), 1);
  EXPECT_DOUBLE_EQ(distance_to_sphere({0, 0, 1}, {0, 0, 1}, 1), 1);
  EXPECT_DOUBLE_EQ(distance_to_torus({3, 0, 0}, 2, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(distance_to_torus({0, 0, 0}, 2, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(ellipsoid_residual({0, 2, 0}, 1, 2, 3), 0);
}

TEST(Surfaces, ToPointCloud) {
  const auto points = sphere_fibonacci(10);
  const PointCloud cloud = to_point_cloud(points);
  EXPECT_EQ(cloud.positions, points);
  ASSERT_EQ(cloud.input_index.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(cloud.input_index[i], i);
  EXPECT_EQ(cloud.points_in_file, 10u);
  EXPECT_EQ(cloud.dropped_nonfinite, 0u);
}

TEST(Surfaces, WriteXyzRoundTripsExactly) {
  const TempDir dir("xyz");
  auto points = sphere_uniform(200, 1e3, {1e6, -2e5, 3}, 8);
  points.push_back({0, -0.0, 1e-300});
  write_xyz(dir / "points.xyz", points);
  std::ifstream in(dir / "points.xyz");
  std::vector<Vec3> back;
  for (Vec3 p; in >> p.x >> p.y >> p.z;) back.push_back(p);
  EXPECT_EQ(back, points);
}

}  // namespace
}  // namespace crust::test
