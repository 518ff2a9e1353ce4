// The edges with exactly one triangle.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

/// Number of edges of `triangles` (over vertex_count vertices) with exactly one triangle.
std::size_t count_boundary_edges(const std::vector<Triangle>& triangles, std::size_t vertex_count);

}  // namespace crust
