// Synthetic open surfaces (known boundaries) and closed ones with holes punched in the
// sampling, for the repair tests.
#pragma once

#include <cstdint>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::test {

/// Upper unit hemisphere (z >= 0), area-uniform; one boundary loop (the equator).
std::vector<Vec3> hemisphere(std::size_t n, std::uint64_t seed = 1);

/// Height field z = 0.15 sin(2x) cos(3y) over a star-shaped outline r < 1 + 0.25 sin(5 phi);
/// one boundary loop.
std::vector<Vec3> terrain(std::size_t n, std::uint64_t seed = 1);

/// Cylinder of radius 1, height 3 (z in [0, 3]), open at both ends: two boundary loops.
std::vector<Vec3> open_cylinder(std::size_t n, std::uint64_t seed = 1);

/// Wavy annulus 0.5 <= r <= 1.2, z = 0.1 sin(3 phi) r: two boundary loops.
std::vector<Vec3> wavy_annulus(std::size_t n, std::uint64_t seed = 1);

/// Removes the points within geodesic-ish (chord) distance `radius` of each centre.
std::vector<Vec3> punch_holes(const std::vector<Vec3>& points, const std::vector<Vec3>& centres, double radius);
std::vector<Vec3> punch_holes(const std::vector<Vec3>& points, const std::vector<std::pair<Vec3, double>>& discs);

}  // namespace crust::test
