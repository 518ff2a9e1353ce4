// Poles and average normals of every point.
#include "crust/core/poles.hpp"

#include "crust/util/progress.hpp"

#include <tbb/parallel_for.h>

namespace crust {

Poles find_poles(const Vec3& p, std::span<const Vec3> voronoi_vertices, const Vec3& hull_direction) {
  Poles poles;
  if (squared_norm(hull_direction) > 0) {
    poles.positive = normalized(hull_direction);
    poles.positive_at_infinity = true;
  } else {
    double best = -1;
    for (const Vec3& v : voronoi_vertices) {
      const double d = squared_norm(v - p);
      if (d > best) best = d, poles.positive = v - p;
    }
  }
  double best = -1;
  for (const Vec3& v : voronoi_vertices) {
    const Vec3 to = v - p;
    const double d = squared_norm(to);
    if (dot(to, poles.positive) < 0 && d > best) {
      best = d;
      poles.negative = to;
      poles.has_negative = true;
    }
  }
  return poles;
}

Vec3 average_normal(const Vec3& p, std::span<const Vec3> voronoi_vertices, const Poles& poles) {
  if (poles.positive_at_infinity) return poles.positive;
  Vec3 sum;
  for (const Vec3& v : voronoi_vertices)
    if (dot(v - p, poles.positive) > 0) sum += v - p;
  return normalized(squared_norm(sum) > 0 ? sum : poles.positive);
}

Vec3 outward_face_normal(const std::vector<Vec3>& points, const Tetrahedra& tets, CellId c, int i) {
  const Triangle f = cell_face(tets, c, i);
  const Vec3& a = points[f[0]];
  Vec3 n = cross(points[f[1]] - a, points[f[2]] - a);
  if (dot(n, points[tets.vertices[c][i]] - a) > 0) n = -n;
  return normalized(n);
}

std::vector<Vec3> estimate_normals(const std::vector<Vec3>& points, const Tetrahedra& tets,
                                   const std::vector<Vec3>& centres, const PointCells& incidence,
                                   NormalMethod method, Progress* progress) {
  std::vector<Vec3> normals(points.size());
  if (progress) progress->set_total(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 1024), [&](const auto& range) {
    std::vector<Vec3> cell_centres;
    for (std::size_t p = range.begin(); p != range.end(); ++p) {
      cell_centres.clear();
      Vec3 hull_direction;
      for (std::size_t k = incidence.offsets[p]; k < incidence.offsets[p + 1]; ++k) {
        const CellId c = incidence.cells[k];
        cell_centres.push_back(centres[c]);
        for (int i = 0; i < 4; ++i)
          if (tets.neighbours[c][i] == kNone && tets.vertices[c][i] != p)
            hull_direction += outward_face_normal(points, tets, c, i);
      }
      const Poles poles = find_poles(points[p], cell_centres, hull_direction);
      normals[p] = method == NormalMethod::average ? average_normal(points[p], cell_centres, poles)
                                                   : normalized(poles.positive);
    }
    if (progress) progress->advance(range.size());
  });
  return normals;
}

}  // namespace crust
