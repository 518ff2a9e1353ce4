// Internal: the pass of the hole filling after ear cutting, for loops it left open: the
// patch around a hole re-triangulated in a plane, or the hole closed in a plane embedding of
// that patch where it is too crumpled for a plane (noise on thin parts); sampling-gap
// candidates in an embedding too, when the new triangles lie over points.
#pragma once

#include <optional>
#include <vector>

#include "crust/repair/hole_filling.hpp"
#include "crust/util/types.hpp"
#include "repair/gap_support.hpp"

namespace crust::detail {

/// Which loops the passes after ear cutting close (see HoleLimits and gap_patch_supported).
struct ClosingRules {
  std::size_t max_edges = 50;   // holes (see HoleLimits)
  double closed_fraction = 0;   // RepairParams::max_hole_fraction
  double gap_fraction = 0;      // RepairParams::max_gap_fraction: candidates need support
  double gap_support = 1.5;     // RepairParams::gap_support
};

/// Closes the loops that ear cutting left open. Holes (at a sharp corner both diagonals of the last quad
/// may exist already): the triangles around, 1 to 3 rings, are re-triangulated together with
/// the hole in the plane of their summed normals, or where that patch is too crumpled to
/// project onto a plane (noise on thin parts), the hole is closed in a plane embedding of the
/// patch (embedded_hole_fill.hpp), the patch's own triangles kept. Sampling-gap candidates
/// the same way in an embedding, when the new triangles lie over points.
/// Patches are whole vertex rings and rings grown as discs (disc_patch.hpp), 1 to 3 rings;
/// a fill in an embedding must not turn back against the mesh along all its edges (the rim of
/// a flat disc would). Updates `stats`; `lookup` is the gap test's (gap_patch_supported).
void close_by_patches(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                      std::vector<Triangle>& triangles, const ClosingRules& rules, std::optional<PointLookup>& lookup,
                      HoleFillingStats& stats);

}  // namespace crust::detail
