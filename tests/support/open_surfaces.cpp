#include "support/open_surfaces.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "support/surfaces.hpp"

namespace crust::test {
namespace {

constexpr double kPi = std::numbers::pi;

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<Vec3> hemisphere(std::size_t n, std::uint64_t seed) {
  std::vector<Vec3> out;
  for (const Vec3& p : sphere_uniform(2 * n + 64, 1.0, {}, seed))
    if (p.z >= 0 && out.size() < n) out.push_back(p);
  return out;
}

std::vector<Vec3> terrain(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> out;
  while (out.size() < n) {
    const double x = 2.5 * uniform(rng) - 1.25, y = 2.5 * uniform(rng) - 1.25;
    const double r = std::hypot(x, y), phi = std::atan2(y, x);
    if (r >= 1 + 0.25 * std::sin(5 * phi)) continue;
    out.push_back({x, y, 0.15 * std::sin(2 * x) * std::cos(3 * y)});
  }
  return out;
}

std::vector<Vec3> open_cylinder(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * kPi * uniform(rng);
    out.push_back({std::cos(phi), std::sin(phi), 3 * uniform(rng)});
  }
  return out;
}

std::vector<Vec3> wavy_annulus(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> out;
  while (out.size() < n) {
    const double x = 2.4 * uniform(rng) - 1.2, y = 2.4 * uniform(rng) - 1.2;
    const double r = std::hypot(x, y);
    if (r < 0.5 || r > 1.2) continue;
    out.push_back({x, y, 0.1 * std::sin(3 * std::atan2(y, x)) * r});
  }
  return out;
}

std::vector<Vec3> punch_holes(const std::vector<Vec3>& points, const std::vector<std::pair<Vec3, double>>& discs) {
  std::vector<Vec3> out;
  for (const Vec3& p : points) {
    bool inside = false;
    for (const auto& [c, r] : discs) inside |= norm(p - c) < r;
    if (!inside) out.push_back(p);
  }
  return out;
}

std::vector<Vec3> punch_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& centres, double radius) {
  std::vector<std::pair<Vec3, double>> discs;
  for (const Vec3& c : centres) discs.emplace_back(c, radius);
  return punch_holes(points, discs);
}

}  // namespace crust::test
