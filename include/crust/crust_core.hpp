// The CRUST core (thesis chapter 8), one pass: Delaunay -> circumcentres -> poles and
// normals -> Voronoi filtering -> tetrahedra prefiltering -> manifold extraction.
#pragma once

#include <vector>

#include "crust/crust_params.hpp"
#include "crust/report.hpp"
#include "crust/types.hpp"

namespace crust {

/// Reconstructs oriented triangles over `points` (recentred, pairwise distinct); records
/// one stage per step in `report`. `threads` is the run's worker count.
std::vector<Triangle> crust_reconstruct(const std::vector<Vec3>& points, const CrustParams& params, int threads,
                                        Report& report);

}  // namespace crust
