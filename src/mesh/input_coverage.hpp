// Internal: how many input points a mesh interpolates (`crust inspect --points`).
#pragma once

#include <vector>

#include "crust/util/types.hpp"

namespace crust {

/// Fraction of `points` (absolute coordinates) that coincide with a vertex used by a
/// triangle of `mesh` (at origin + vertex): exactly, or else within 1e-9 of the bounding-box
/// diagonal of those vertices (the origin round trip of a mesh read from disk can move a
/// coordinate by an ulp), or within `tolerance` when that is more (a quantized file: its
/// step). 0 when there are no points.
double used_input_fraction(const Mesh& mesh, const std::vector<Vec3>& points, double tolerance = 0);

}  // namespace crust
