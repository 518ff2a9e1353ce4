// Internal to the pipeline: the mesh repair stages after the manifold extraction (thesis chapter 9), each step switchable:
//   fan filtering (9.1, then its triangle holes of three edges are filled at once)
//   -> boundary filtering (9.2) -> hole tracing and filling (9.3).
#pragma once

#include <vector>

#include "crust/repair/repair_params.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Repairs `triangles` (over `points`, with unit point normals of arbitrary sign) in place;
/// records one report stage per step with its counts and the boundary edges left after it.
/// With `stray_vertices`, receives the vertices of the stray components removed.
void repair_mesh(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, std::vector<Triangle>& triangles,
                 const RepairParams& params, Report& report, std::vector<PointId>* stray_vertices = nullptr);

}  // namespace crust
