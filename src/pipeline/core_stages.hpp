// Internal to the pipeline: the CRUST stages (thesis chapter 8), one pass: Delaunay -> circumcentres -> poles and
// normals -> Voronoi filtering -> tetrahedra prefiltering -> manifold extraction.
#pragma once

#include <vector>

#include "crust/core/crust_params.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct CrustResult {
  std::vector<Triangle> triangles;  // oriented, over the input point ids
  std::vector<Vec3> normals;        // unit point normals from the Voronoi cells (sign arbitrary)
};

/// Reconstructs oriented triangles over `points` (recentred, pairwise distinct); records
/// one stage per step in `report`. `threads` is the run's worker count.
CrustResult crust_reconstruct(const std::vector<Vec3>& points, const CrustParams& params, int threads, Report& report);

}  // namespace crust
