// Internal: distances between a mesh and a reference surface (a mesh or a point set), from
// area-uniform samples. CGAL (AABB tree, kd-tree) stays in surface_distance.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "crust/mesh/inspect.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// `n` points uniform by area on the triangles of `mesh`, in absolute coordinates
/// (origin + vertex). Deterministic for a given seed (raw std::mt19937_64 output only).
/// Empty when the mesh has no triangle of positive area.
std::vector<Vec3> sample_surface(const Mesh& mesh, std::size_t n, std::uint64_t seed);

/// At most `n` of the points, a deterministic random subset kept in their order (as
/// surface_distances takes the samples of a point reference).
std::vector<Vec3> subsample_points(const std::vector<Vec3>& points, std::size_t n, std::uint64_t seed);
/// Distances from each query (absolute) to the triangles of positive area of `mesh`.
std::vector<double> distances_to_mesh(const Mesh& mesh, const std::vector<Vec3>& queries);
/// Distances from each query to the nearest of `points` (all absolute).
std::vector<double> distances_to_point_set(const std::vector<Vec3>& points, const std::vector<Vec3>& queries);
/// The summary of both directions (mesh to reference, reference to mesh), relative to `diagonal`.
DistanceSummary combine_distances(const std::vector<double>& to_ref, const std::vector<double>& to_recon, double diagonal);

/// Distances from `recon` to the reference (exactly one of `ref_mesh`, `ref_points` is
/// non-null; points in absolute coordinates), divided by the reference's bounding-box
/// diagonal (of its referenced vertices for a mesh). `samples` points per surface; a point
/// reference stands for its own samples (a deterministic subset when it has more).
/// Throws crust::Error (geometry) when either surface has nothing to sample.
DistanceSummary surface_distances(const Mesh& recon, const Mesh* ref_mesh,
                                  const std::vector<Vec3>* ref_points, std::size_t samples,
                                  std::uint64_t seed);

}  // namespace crust
