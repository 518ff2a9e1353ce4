// Voronoi filtering of the Delaunay faces.
#include "crust/core/voronoi_filter.hpp"

#include <cmath>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "crust/core/poles.hpp"
#include "crust/util/progress.hpp"
#include "crust/core/voronoi.hpp"

namespace crust {

namespace {

// cos of the angle between w - p and the unit normal n (1 when w == p).
double cos_to(const Vec3& p, const Vec3& n, const Vec3& w) {
  const Vec3 d = w - p;
  const double len = norm(d);
  return len > 0 ? dot(d, n) / len : 1.0;
}

bool edge_test(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& w2, double sin_theta) {
  const double ca = cos_to(p, n, w1), cb = cos_to(p, n, w2);
  return std::fmin(ca, cb) <= sin_theta && std::fmax(ca, cb) >= -sin_theta;
}

bool ray_test(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& outward, double sin_theta) {
  const Vec3 n_out = dot(n, outward) < 0 ? -n : n;
  return -cos_to(p, n_out, w1) > -sin_theta;  // <(p - w1, n_out) < pi/2 + theta
}

}  // namespace

// With a = <(w1 - p, n) and b = <(w2 - p, n): max(a, b) >= pi/2 - theta and
// min(a, b) <= pi/2 + theta, i.e. min(cos a, cos b) <= sin theta and
// max(cos a, cos b) >= -sin theta. No acos in the inner loop.
bool edge_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& w2, double theta) {
  return edge_test(p, n, w1, w2, std::sin(theta));
}

bool ray_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& outward, double theta) {
  return ray_test(p, n, w1, outward, std::sin(theta));
}

int mirror_index(const Tetrahedra& tets, CellId c, CellId d) {
  for (int j = 0; j < 4; ++j)
    if (tets.neighbours[d][j] == c) return j;
  return -1;
}

FaceMarks mark_surface_faces(const std::vector<Vec3>& points, const Tetrahedra& tets,
                             const std::vector<Vec3>& centres, const std::vector<Vec3>& normals,
                             double theta, Progress* progress) {
  const double sin_theta = std::sin(theta);
  FaceMarks owned(tets.size(), 0);
  if (progress) progress->set_total(tets.size());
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
          marked = d == kNone ? ray_test(points[p], normals[p], centres[c], outward, sin_theta)
                              : edge_test(points[p], normals[p], centres[c], centres[d], sin_theta);
        }
        if (marked) mask |= std::uint8_t(1u << i);
      }
      owned[c] = mask;
    }
    if (progress) progress->advance(r.size());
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
