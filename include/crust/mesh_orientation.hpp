// Orientation of closed components.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/types.hpp"

namespace crust {

/// Turns every closed edge-connected component with negative signed volume inside out, so
/// closed surfaces face outwards. Returns the number of components flipped.
std::size_t orient_closed_components_outward(const std::vector<Vec3>& points, std::vector<Triangle>& triangles);

}  // namespace crust
