// Synthetic point sets on analytic surfaces, with exact ground truth for tests.
// Every sampler is deterministic for a given seed: it draws only raw std::mt19937_64
// output (fully specified by the standard), never a library distribution.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::test {

/// n points uniformly distributed on a sphere (normalised Gaussian vectors).
std::vector<Vec3> sphere_uniform(std::size_t n, double radius = 1.0, Vec3 centre = {},
                                 std::uint64_t seed = 1);

/// n points on a Fibonacci spiral around the origin: near-uniform, no randomness.
std::vector<Vec3> sphere_fibonacci(std::size_t n, double radius = 1.0);

/// n points on a sphere around the origin whose density grows linearly in z, from 1 at the
/// south pole to `density_ratio` at the north pole (rejection sampling on z).
std::vector<Vec3> sphere_nonuniform(std::size_t n, double radius = 1.0, std::uint64_t seed = 1,
                                    double density_ratio = 8.0);

/// n points uniform by area on the ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1: sphere
/// samples mapped by diag(a, b, c), kept with probability proportional to the area scale
/// |grad| (the norm of (x/a^2, y/b^2, z/c^2)).
std::vector<Vec3> ellipsoid(std::size_t n, double a, double b, double c, std::uint64_t seed = 1);

/// n points uniform by area on the torus around the z axis with major radius R and tube
/// radius r: ((R + r cos v) cos u, (R + r cos v) sin u, r sin v), v kept with probability
/// (R + r cos v) / (R + r).
std::vector<Vec3> torus(std::size_t n, double R, double r, std::uint64_t seed = 1);

/// The points with Gaussian noise of standard deviation `sigma` added to each coordinate.
std::vector<Vec3> with_noise(std::vector<Vec3> points, double sigma, std::uint64_t seed);

/// The points with `count` stray points appended, uniform in the cube [-half_width, half_width]^3
/// (std::mt19937 seeded with `seed`).
std::vector<Vec3> with_strays(std::vector<Vec3> points, std::size_t count, double half_width, unsigned seed);

/// Root mean square of distance_to_sphere over the points.
double rms_distance_to_sphere(const std::vector<Vec3>& points, const Vec3& centre, double radius);

/// Unsigned distance from p to the sphere.
double distance_to_sphere(const Vec3& p, const Vec3& centre, double radius);
/// Unsigned distance from p to the torus of torus() (centre at the origin, axis z).
double distance_to_torus(const Vec3& p, double R, double r);
/// (x/a)^2 + (y/b)^2 + (z/c)^2 - 1: zero on the ellipsoid.
double ellipsoid_residual(const Vec3& p, double a, double b, double c);

/// The points as a reader would return them: input_index 0..n-1, points_in_file = n.
PointCloud to_point_cloud(const std::vector<Vec3>& points);

/// Writes "x y z" lines with shortest round-trip formatting. Throws crust::Error (resource).
void write_xyz(const std::filesystem::path& path, const std::vector<Vec3>& points);

}  // namespace crust::test
