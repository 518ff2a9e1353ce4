#include "support/surfaces.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include "crust/util/error.hpp"

namespace crust::test {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

/// Uniform in [0, 1) from the top 53 bits: the same sequence on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Standard normal by Box-Muller (the second value is discarded for simplicity).
double gaussian(std::mt19937_64& rng) {
  const double u = 1.0 - uniform01(rng);  // (0, 1]: log(u) is finite
  const double v = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u)) * std::cos(kTwoPi * v);
}

/// A uniformly distributed unit vector.
Vec3 unit_vector(std::mt19937_64& rng) {
  for (;;) {
    const Vec3 g{gaussian(rng), gaussian(rng), gaussian(rng)};
    const double n = norm(g);
    if (n > 1e-12) return g / n;
  }
}

}  // namespace

std::vector<Vec3> sphere_uniform(std::size_t n, double radius, Vec3 centre, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) p = centre + unit_vector(rng) * radius;
  return points;
}

std::vector<Vec3> sphere_fibonacci(std::size_t n, double radius) {
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Vec3> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * static_cast<double>(i);
    points[i] = Vec3{rho * std::cos(phi), rho * std::sin(phi), z} * radius;
  }
  return points;
}

std::vector<Vec3> sphere_nonuniform(std::size_t n, double radius, std::uint64_t seed,
                                    double density_ratio) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> points;
  points.reserve(n);
  const double top = std::max(1.0, density_ratio);
  while (points.size() < n) {
    const Vec3 u = unit_vector(rng);
    const double density = 1.0 + (density_ratio - 1.0) * 0.5 * (1.0 + u.z);
    if (uniform01(rng) * top < density) points.push_back(u * radius);
  }
  return points;
}

std::vector<Vec3> ellipsoid(std::size_t n, double a, double b, double c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> points;
  points.reserve(n);
  const double smallest = std::min({a, b, c});  // 1 / smallest bounds the area scale below
  while (points.size() < n) {
    const Vec3 u = unit_vector(rng);
    const double scale = norm(Vec3{u.x / a, u.y / b, u.z / c});
    if (uniform01(rng) < scale * smallest) points.push_back(Vec3{a * u.x, b * u.y, c * u.z});
  }
  return points;
}

std::vector<Vec3> torus(std::size_t n, double R, double r, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> points;
  points.reserve(n);
  while (points.size() < n) {
    const double u = kTwoPi * uniform01(rng);
    const double v = kTwoPi * uniform01(rng);
    const double ring = R + r * std::cos(v);
    if (uniform01(rng) * (R + r) < ring)
      points.push_back(Vec3{ring * std::cos(u), ring * std::sin(u), r * std::sin(v)});
  }
  return points;
}

std::vector<Vec3> with_noise(std::vector<Vec3> points, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (Vec3& p : points) p += Vec3{gaussian(rng), gaussian(rng), gaussian(rng)} * sigma;
  return points;
}

std::vector<Vec3> with_strays(std::vector<Vec3> points, std::size_t count, double half_width, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> box(-half_width, half_width);
  for (std::size_t i = 0; i < count; ++i) points.push_back({box(random), box(random), box(random)});
  return points;
}

double distance_to_sphere(const Vec3& p, const Vec3& centre, double radius) {
  return std::abs(norm(p - centre) - radius);
}

double rms_distance_to_sphere(const std::vector<Vec3>& points, const Vec3& centre, double radius) {
  double s = 0;
  for (const Vec3& p : points) s += std::pow(distance_to_sphere(p, centre, radius), 2);
  return points.empty() ? 0.0 : std::sqrt(s / static_cast<double>(points.size()));
}

double distance_to_torus(const Vec3& p, double R, double r) {
  const double q = std::hypot(p.x, p.y) - R;
  return std::abs(std::hypot(q, p.z) - r);
}

double ellipsoid_residual(const Vec3& p, double a, double b, double c) {
  return (p.x / a) * (p.x / a) + (p.y / b) * (p.y / b) + (p.z / c) * (p.z / c) - 1.0;
}

PointCloud to_point_cloud(const std::vector<Vec3>& points) {
  PointCloud cloud;
  cloud.positions = points;
  cloud.input_index.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) cloud.input_index[i] = i;
  cloud.points_in_file = points.size();
  return cloud;
}

void write_xyz(const std::filesystem::path& path, const std::vector<Vec3>& points) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw resource_error("write_xyz: cannot create " + path.string());
  std::string line;
  char buffer[32];
  for (const Vec3& p : points) {
    line.clear();
    for (int i = 0; i < 3; ++i) {
      const auto result = std::to_chars(buffer, buffer + sizeof buffer, p[i]);
      line.append(buffer, result.ptr);
      line.push_back(i < 2 ? ' ' : '\n');
    }
    out << line;
  }
  out.close();
  if (!out) throw resource_error("write_xyz: cannot write " + path.string());
}

}  // namespace crust::test
