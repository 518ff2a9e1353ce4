#include "repair/patch_closing.hpp"

#include <algorithm>

#include "mesh/disc_patch.hpp"
#include "mesh/embedded_hole_fill.hpp"
#include "mesh/fold_test.hpp"
#include "mesh/patch_retriangulation.hpp"
#include "repair/boundary_loops.hpp"
#include "repair/ear_evaluation.hpp"
#include "repair/hole_limits.hpp"

namespace crust::detail {

namespace {

/// Replaces the patch's triangles by `r` (as many or more), appending the rest; the faces
/// overwritten go into `replaced` with their former corners.
void replace_patch(std::vector<Triangle>& triangles, const std::vector<FaceId>& patch, const std::vector<Triangle>& r,
                   std::vector<std::pair<FaceId, Triangle>>& replaced) {
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (i < patch.size()) {
      replaced.emplace_back(patch[i], triangles[patch[i]]);
      triangles[patch[i]] = r[i];
    } else {
      triangles.push_back(r[i]);
    }
  }
}

/// Whether every edge of the loop still has one triangle (an earlier patch may have closed it).
bool still_open(const std::vector<Triangle>& triangles, const VertexTriangles& vt, const std::vector<PointId>& loop) {
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const PointId a = loop[i], b = loop[(i + 1) % loop.size()];
    std::size_t count = 0;
    for (const FaceId f : vt.of(a)) count += has_vertex(triangles[f], b) ? 1 : 0;
    if (count != 1) return false;
  }
  return true;
}

/// Whether the triangles `fill` (closing holes of `triangles`, `vt` its rows) may stay: none
/// is degenerate, and they do not turn back against the mesh all around (at least one edge
/// they share with the mesh turns by at most the hole fold limit). An embedding guarantees
/// the topology only: the rim of a flat disc, coned and filled, would lie back onto the disc
/// along every rim edge. In a crumpled region the neighbours themselves are folded, so a fill
/// that turns against some of them is still the best closure there (the noisy dragon: 21
/// more loops closed for 35 more folded triangles, with 144 before). Sampling-gap candidates,
/// larger, must also face like the mesh at their corners (gap_patch_supported): the ears of
/// an embedding fill curl along a rim, so that the rim of a sheet is refused by its facing,
/// not by its folds.
bool fill_fits(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, const VertexTriangles& vt,
               const std::vector<Triangle>& fill) {
  const auto normal = [&](const Triangle& t) { return triangle_normal(points[t[0]], points[t[1]], points[t[2]]); };
  std::size_t shared = 0, folded = 0;
  for (const Triangle& t : fill) {
    const Vec3 n = normal(t);
    if (!(norm(n) > 0)) return false;
    for (int k = 0; k < 3; ++k) {
      const PointId a = t[k], b = t[(k + 1) % 3];
      for (const FaceId g : vt.of(a))
        if (has_vertex(triangles[g], b)) {
          ++shared;
          folded += accurate_angle(n, normal(triangles[g])) > kHoleFoldLimit ? 1 : 0;
        }
    }
  }
  return folded < shared;
}

/// Patches around a hole, 1 to 3 rings: whole vertex rings (grow_patch) and rings grown as
/// discs (disc_patches).
struct PatchesAround {
  std::vector<std::vector<FaceId>> rings, discs;

  PatchesAround(const std::vector<Triangle>& triangles, const VertexTriangles& vt, const std::vector<PointId>& loop)
      : discs(disc_patches(triangles, vt, loop, 3)) {
    std::vector<FaceId> ring = triangles_at(vt, loop);
    for (int r = 1; r <= 3; ++r, ring = grow_patch(triangles, vt, ring)) rings.push_back(ring);
  }
  /// All of them, the whole rings first or last, none twice.
  std::vector<std::vector<FaceId>> in_order(bool whole_rings_first) const {
    std::vector<std::vector<FaceId>> out = whole_rings_first ? rings : discs;
    for (const std::vector<FaceId>& p : whole_rings_first ? discs : rings)
      if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
    return out;
  }
};

/// The planar re-triangulation of a patch around a hole (replaced in place), the first of
/// `patches` (growing) that fits; false when none does.
bool close_in_plane(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, const VertexTriangles& vt,
                    const std::vector<std::vector<FaceId>>& patches, HoleFillingStats& stats,
                    std::vector<std::pair<FaceId, Triangle>>& replaced) {
  for (const std::vector<FaceId>& patch : patches) {
    Vec3 normal{0, 0, 0};
    for (const FaceId f : patch) normal += triangle_normal(points[triangles[f][0]], points[triangles[f][1]], points[triangles[f][2]]);
    const std::optional<std::vector<Triangle>> r = retriangulate_patch(points, triangles, vt, patch, normal);
    if (!r || r->size() <= patch.size()) continue;
    replace_patch(triangles, patch, *r, replaced);
    stats.triangles_added += r->size() - patch.size();
    return true;
  }
  return false;
}

/// The hole closed in a plane embedding of a patch around it (appended), the first of
/// `patches` that fits; for a sampling gap only when the new triangles lie over points.
bool close_in_embedding(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, const VertexTriangles& vt,
                        const std::vector<std::vector<FaceId>>& patches, const std::vector<PointId>& loop,
                        double gap_support, std::optional<PointLookup>& lookup, HoleFillingStats& stats) {
  for (const std::vector<FaceId>& patch : patches) {
    const std::optional<std::vector<Triangle>> r = fill_holes_in_embedding(points, triangles, vt, patch);
    if (!r || !fill_fits(points, triangles, vt, *r)) continue;
    const std::size_t first = triangles.size();
    triangles.insert(triangles.end(), r->begin(), r->end());
    if (gap_support > 0 && !gap_patch_supported(points, triangles, first, vt, loop, gap_support, lookup)) {
      triangles.resize(first);
      continue;
    }
    stats.triangles_added += r->size();
    ++stats.embedding_filled;
    return true;
  }
  return false;
}

}  // namespace

void close_by_patches(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                      std::vector<Triangle>& triangles, const ClosingRules& rules, std::optional<PointLookup>& lookup,
                      HoleFillingStats& stats) {
  VertexTriangles vt = vertex_triangles(triangles, points.size());
  HoleLimits limits(triangles, points.size(), rules.max_edges, rules.closed_fraction, rules.gap_fraction);
  std::vector<std::pair<FaceId, Triangle>> replaced;
  for (const TracedLoop& loop : trace_loops(points, normals, triangles, vt)) {
    if (!still_open(triangles, vt, loop.vertices)) continue;
    const std::size_t first_new = triangles.size();
    replaced.clear();
    const bool hole = is_hole(points, triangles, vt, loop.vertices, limits.of(loop.vertices[0]), true);
    if (hole) {
      const PatchesAround around(triangles, vt, loop.vertices);  // the planar attempt leaves the mesh as it is
      if (!close_in_plane(points, triangles, vt, around.in_order(true), stats, replaced) &&
          !close_in_embedding(points, triangles, vt, around.in_order(false), loop.vertices, 0, lookup, stats))
        continue;
      --stats.partly_filled;
      ++stats.patch_filled;
    } else {
      if (rules.gap_fraction <= 0 || loop.vertices.size() > limits.gap_of(loop.vertices[0])) continue;
      if (!close_in_embedding(points, triangles, vt, PatchesAround(triangles, vt, loop.vertices).in_order(false),
                              loop.vertices, rules.gap_support, lookup, stats))
        continue;
      --stats.left_open;
      --stats.gaps_unsupported;
      ++stats.gaps_filled;
    }
    ++stats.filled;
    update_vertex_triangles(vt, triangles, replaced, first_new);  // the rows of this hole's vertices only
  }
}

}  // namespace crust::detail
