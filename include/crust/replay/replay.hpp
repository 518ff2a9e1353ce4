// The backward replay of the decimation (thesis 12.1, our implementation of its future work):
// iterations in reverse; each merged vertex splits into its two children: one takes over
// the vertex, the other is projected along the vertex normal into the vertex's star and
// inserted by splitting the triangle it falls in, then local edge flips restore a
// Delaunay-like condition in the tangent plane, never creating a non-manifold edge, a
// duplicate face or a fold-over. Both children take their own positions; at the end every
// vertex is an original point.
#pragma once

#include <cstdint>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// How the replay runs in parallel: regions of consecutive vertices along a Morton curve,
/// each replayed by one task; splits that reach outside their region are retried in regions
/// 8 and 64 times bigger, then sequentially. Internal tuning, not a config key: the result
/// depends on these (the regions), never on the number of threads.
struct ReplayParams {
  std::uint32_t cell_vertices = 16384;          // vertices per region in the first round
  std::uint32_t parallel_min_vertices = 65536;  // levels with fewer vertices run sequentially
};

/// What the replay did (the report's stage "replay"): splits, flips, sector misses,
/// fold-overs left, splits retried and done sequentially, the corner table's peak bytes per
/// vertex; reduced points that were not in the mesh and were joined back into it from their
/// nearest vertex (`rejoined`) or could not be placed (`not_placed`: no vertex within 8
/// median edge lengths, or on the same point as one), and the original points that are no
/// vertex (`missing_leaves`: under those not placed, or under reduced points left out on
/// purpose, such as stray components; `left_out_leaves` of them are under those).
struct ReplayStats {
  std::uint64_t vertices = 0, triangles = 0, splits = 0, splits_retried = 0, splits_sequential = 0, flips = 0,
                blocked_flips = 0, unfold_flips = 0, boundary_growths = 0, walks_blocked = 0, swapped_children = 0,
                sector_misses = 0, fold_overs = 0, missing_leaves = 0, rejoined = 0, not_placed = 0,
                left_out_leaves = 0;
  double bytes_per_vertex = 0;
  template <class F>
  void each(F&& f) const {
    f("vertices", vertices), f("triangles", triangles), f("splits", splits), f("splits_retried", splits_retried);
    f("splits_sequential", splits_sequential), f("flips", flips), f("blocked_flips", blocked_flips);
    f("unfold_flips", unfold_flips), f("boundary_growths", boundary_growths), f("walks_blocked", walks_blocked);
    f("swapped_children", swapped_children), f("sector_misses", sector_misses), f("fold_overs", fold_overs);
    f("missing_leaves", missing_leaves), f("rejoined", rejoined), f("not_placed", not_placed);
    f("left_out_leaves", left_out_leaves);
    f("bytes_per_vertex", bytes_per_vertex);
  }
};

/// `reduced`: the reconstruction of the decimated points, vertex_input_index = the reduced
/// point of each vertex (its node is decimation.reduced_nodes[point]). Reduced points that
/// are not vertices are joined back into the mesh first (see ReplayStats), except those in
/// `left_out` (e.g. removed as stray components). Returns the mesh of the original points:
/// vertex_input_index = file index (through `grid`, the first grid), positions relative to
/// grid.origin(). `stats`, when given, receives what it did.
Mesh replay_merges(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                   const ReplayParams& params = {}, ReplayStats* stats = nullptr,
                   const std::vector<std::uint64_t>* left_out = nullptr);

struct FoldRepair {
  std::uint64_t before = 0, after = 0, flips = 0;  // fold-overs before and after, edge flips made
};

/// Flips edges away from triangles that face against their neighbours (the replay's
/// unfolding, on any mesh, e.g. after the denoised points moved back to the raw scan). The
/// vertices do not move; only the triangles change. With `reference_normals` (per vertex,
/// e.g. of the surface before the vertices moved), triangles facing against those are
/// flipped away first.
FoldRepair repair_fold_overs(Mesh& mesh, const std::vector<Vec3>* reference_normals = nullptr);

}  // namespace crust
