// Internal: the last pass of the hole filling, for loops that ear cutting and the planar
// re-triangulation left open: CGAL's polyline patch, after peeling the triangles it would
// fold onto.
#pragma once

#include <optional>
#include <vector>

#include "crust/repair/hole_filling.hpp"
#include "repair/gap_support.hpp"
#include "repair/patch_closing.hpp"
#include "crust/util/types.hpp"

namespace crust::detail {


/// Each round traces the loops, closes every hole or supported gap candidate whose polyline
/// patch fits the mesh, and peels, for each loop where the patch would fold onto few of its
/// neighbours (at most an eighth of its edges, at least one), the neighbour it folds onto most
/// (a crumpled triangle hanging over the hole: on a flat rim every edge folds, so rims are
/// never peeled). A triangle is peeled only when its three vertices keep another triangle.
/// Rounds stop when nothing was peeled, after kPeelRounds at most. Updates `stats`; `lookup`
/// is the gap test's, shared with the ear-cutting pass (gap_patch_supported).
void close_by_peeling(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                      std::vector<Triangle>& triangles, const ClosingRules& rules, std::optional<PointLookup>& lookup,
                      HoleFillingStats& stats);

inline constexpr int kPeelRounds = 8;

}  // namespace crust::detail
