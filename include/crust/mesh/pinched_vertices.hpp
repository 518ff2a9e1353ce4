// Pinched vertices: a vertex whose triangles form more than one fan (two surface sheets
// touching at a point). The manifold extraction can leave some where two growth fronts met
// and the wedge between them could not be closed.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

/// Removes, at every pinched vertex, the triangles of all fans but the largest, until no
/// vertex is pinched (removing triangles can split a neighbour's fan). Returns the number
/// of triangles removed. Assumes no edge has more than two triangles. With `suspects`, only
/// those vertices (and the neighbours of removed triangles) are examined.
std::size_t remove_pinched_fans(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                const std::vector<PointId>* suspects = nullptr);

}  // namespace crust
