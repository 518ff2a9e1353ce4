// Voronoi filtering of the Delaunay faces.
#include "crust/voronoi_filter.hpp"

#include <cmath>
#include <numbers>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "crust/poles.hpp"
#include "crust/voronoi.hpp"

namespace crust {

bool edge_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& w2, double theta) {
  const double a = angle_between(w1 - p, n), b = angle_between(w2 - p, n);
  const double half = std::numbers::pi / 2;
  return std::fmax(a, b) >= half - theta && std::fmin(a, b) <= half + theta;
}

bool ray_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& outward, double theta) {
  const Vec3 n_out = dot(n, outward) < 0 ? -n : n;
  return angle_between(p - w1, n_out) < std::numbers::pi / 2 + theta;
}

int mirror_index(const Tetrahedra& tets, CellId c, CellId d) {
  for (int j = 0; j < 4; ++j)
    if (tets.neighbours[d][j] == c) return j;
  return -1;
}

FaceMarks mark_surface_faces(const std::vector<Vec3>& points, const Tetrahedra& tets,
                             const std::vector<Vec3>& centres, const std::vector<Vec3>& normals,
                             double theta) {
  FaceMarks owned(tets.size(), 0);
  // Pass 1: each face is tested by its owner (the cell with the smaller id, or the only cell).
  tbb::parallel_for(tbb::blocked_range<CellId>(0, static_cast<CellId>(tets.size()), 4096), [&](const auto& r) {
    for (CellId c = r.begin(); c != r.end(); ++c) {
      std::uint8_t mask = 0;
      for (int i = 0; i < 4; ++i) {
        const CellId d = tets.neighbours[c][i];
        if (d != kNone && d < c) continue;
        const Triangle f = cell_face(tets, c, i);
        const Vec3 outward = d == kNone ? outward_face_normal(points, tets, c, i) : Vec3{};
        bool marked = true;
        for (int k = 0; k < 3 && marked; ++k) {
          const PointId p = f[k];
          marked = d == kNone ? ray_crosses_band(points[p], normals[p], centres[c], outward, theta)
                              : edge_crosses_band(points[p], normals[p], centres[c], centres[d], theta);
        }
        if (marked) mask |= std::uint8_t(1u << i);
      }
      owned[c] = mask;
    }
  });
  FaceMarks marks(tets.size(), 0);
  // Pass 2: copy each owner's verdict into the other cell of the face.
  tbb::parallel_for(tbb::blocked_range<CellId>(0, static_cast<CellId>(tets.size()), 4096), [&](const auto& r) {
    for (CellId c = r.begin(); c != r.end(); ++c) {
      std::uint8_t mask = owned[c];
      for (int i = 0; i < 4; ++i) {
        const CellId d = tets.neighbours[c][i];
        if (d == kNone || d > c) continue;
        if (owned[d] & (1u << mirror_index(tets, c, d))) mask |= std::uint8_t(1u << i);
      }
      marks[c] = mask;
    }
  });
  return marks;
}

std::size_t count_marked_faces(const Tetrahedra& tets, const FaceMarks& marks) {
  return tbb::parallel_reduce(
      tbb::blocked_range<CellId>(0, static_cast<CellId>(tets.size()), 8192), std::size_t{0},
      [&](const auto& r, std::size_t n) {
        for (CellId c = r.begin(); c != r.end(); ++c)
          for (int i = 0; i < 4; ++i) {
            const CellId d = tets.neighbours[c][i];
            if ((marks[c] >> i & 1u) && (d == kNone || d > c)) ++n;
          }
        return n;
      },
      std::plus<>());
}

}  // namespace crust
