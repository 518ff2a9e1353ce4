// Adaptive boundary filtering (thesis 9.2).
#include "crust/repair/boundary_filter.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <tbb/parallel_for.h>

#include "crust/util/progress.hpp"
#include "remove_marked.hpp"

namespace crust {
namespace {

// The edges are listed once per triangle corner that holds them, without removing the
// repeats (an edge near p appears up to four times, an outer one twice): the median leans a
// little towards p's own edges and needs no sort, only nth_element. `squared(v, out)`
// appends the squared lengths of the live edges at v.
template <class T, class Squared>
double ring_median(const std::vector<Triangle>& tris, const VertexTriangles& vt,
                   const std::vector<std::uint8_t>& removed, PointId p, const Squared& squared) {
  thread_local std::vector<PointId> ring;
  thread_local std::vector<T> lengths;
  ring.clear();
  lengths.clear();
  squared(p, lengths);
  if (lengths.empty()) return 0;
  for (const FaceId t : vt.of(p))
    if (!removed[t])
      for (const PointId q : tris[t])
        if (q != p) ring.push_back(q);
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  for (const PointId q : ring) squared(q, lengths);
  const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return std::sqrt(static_cast<double>(*mid));
}

struct Filter {
  const std::vector<Vec3>& points;
  const std::vector<Vec3>& normals;
  const std::vector<Triangle>& tris;
  const VertexTriangles& vt;
  const RepairParams& params;

  // The triangles at p that the boundary test rejects (not yet removed).
  void rejects(PointId p, double ref, const std::vector<std::uint8_t>& removed, std::vector<FaceId>& out) const {
    if (ref <= 0) return;
    for (const FaceId t : vt.of(p)) {
      if (removed[t]) continue;
      const Triangle& tr = tris[t];
      const int k = tr[0] == p ? 0 : (tr[1] == p ? 1 : 2);
      const Vec3& a = points[tr[(k + 1) % 3]];
      const Vec3& b = points[tr[(k + 2) % 3]];
      const Vec3 nt = normalized(cross(a - points[p], b - points[p]));
      const double m = params.boundary_c_be + params.boundary_c_se * std::abs(dot(normals[p], nt));
      if (norm(a - points[p]) > m * ref && norm(b - points[p]) > m * ref) out.push_back(t);
    }
  }
};

std::vector<std::array<float, 2>> slot_lengths(const std::vector<Vec3>& points, const std::vector<Triangle>& tris,
                                               const VertexTriangles& vt) {
  std::vector<std::array<float, 2>> len(vt.tris.size());
  tbb::parallel_for(tbb::blocked_range<PointId>(0, static_cast<PointId>(points.size()), 4096), [&](const auto& r) {
    for (PointId v = r.begin(); v != r.end(); ++v)
      for (std::size_t k = vt.offsets[v]; k < vt.offsets[v + 1]; ++k) {
        int j = 0;
        for (const PointId q : tris[vt.tris[k]])
          if (q != v) len[k][j++] = static_cast<float>(squared_norm(points[q] - points[v]));
      }
  });
  return len;
}

// referential_edge on the unfiltered mesh, from the precomputed slot lengths.
double referential_edge_unfiltered(const std::vector<Triangle>& tris, const VertexTriangles& vt,
                                   const std::vector<std::uint8_t>& removed,
                                   const std::vector<std::array<float, 2>>& len, PointId p) {
  return ring_median<float>(tris, vt, removed, p, [&](PointId v, std::vector<float>& out) {
    for (std::size_t k = vt.offsets[v]; k < vt.offsets[v + 1]; ++k) out.insert(out.end(), len[k].begin(), len[k].end());
  });
}

}  // namespace

double referential_edge(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                        const VertexTriangles& vt, const std::vector<std::uint8_t>& removed, PointId p) {
  return ring_median<double>(triangles, vt, removed, p, [&](PointId v, std::vector<double>& out) {
    for (const FaceId t : vt.of(v)) {
      if (removed[t]) continue;
      for (const PointId q : triangles[t])
        if (q != v) out.push_back(squared_norm(points[q] - points[v]));
    }
  });
}

BoundaryFilterStats boundary_filter(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    std::vector<Triangle>& triangles, const RepairParams& params,
                                    Progress* progress) {
  BoundaryFilterStats stats;
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  const Filter filter{points, normals, triangles, vt, params};
  std::vector<std::uint8_t> removed(triangles.size(), 0);

  // First visit of every point, in parallel against the unfiltered mesh: decisions only.
  std::vector<std::atomic<std::uint8_t>> reject(triangles.size());
  {
    const auto len = slot_lengths(points, triangles, vt);
    if (progress) progress->set_total(points.size());
    tbb::parallel_for(tbb::blocked_range<PointId>(0, static_cast<PointId>(points.size()), 4096), [&](const auto& r) {
      std::vector<FaceId> out;
      for (PointId p = r.begin(); p != r.end(); ++p) {
        out.clear();
        filter.rejects(p, referential_edge_unfiltered(triangles, vt, removed, len, p), removed, out);
        for (const FaceId t : out) reject[t].store(1, std::memory_order_relaxed);
      }
      if (progress) progress->advance(r.size());
    });
  }
  // Then the stack of Fig. 9.11: the other corners of deleted triangles are filtered again
  // against the mesh as it is now, until nothing changes.
  std::vector<PointId> stack;
  const auto remove = [&](FaceId t, PointId at) {
    removed[t] = 1;
    ++stats.triangles_removed;
    for (const PointId q : triangles[t])
      if (q != at) stack.push_back(q);
  };
  for (FaceId t = 0; t < triangles.size(); ++t)
    if (reject[t]) remove(t, kNone);
  std::vector<FaceId> out;
  while (!stack.empty()) {
    const PointId p = stack.back();
    stack.pop_back();
    ++stats.points_refiltered;
    out.clear();
    filter.rejects(p, referential_edge(points, triangles, vt, removed, p), removed, out);
    for (const FaceId t : out) remove(t, p);
  }
  detail::remove_marked(triangles, removed);
  return stats;
}

}  // namespace crust
