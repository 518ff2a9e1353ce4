// used_input_fraction: an exact pass over sorted coordinates, then a hash-free grid of
// tolerance-sized cells (a sorted array of cell keys) for the points that missed.
#include "mesh/input_coverage.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace crust {
namespace {

constexpr double kRelativeTolerance = 1e-9;

bool less_xyz(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

/// Absolute positions of the vertices used by a triangle, sorted (x, y, z), no repeats.
std::vector<Vec3> referenced_positions(const Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles)
    for (const PointId v : t) used[v] = true;
  std::vector<Vec3> out;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) out.push_back(mesh.origin + mesh.vertices[v]);
  std::sort(out.begin(), out.end(), less_xyz);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// f(i) for every i in [0, n) in parallel.
template <class F>
void parallel_each(std::size_t n, const F& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
  });
}

using Cell = std::array<std::int64_t, 3>;

/// Vertices bucketed in cubes of side `tol`: a point within `tol` of a vertex lies in the
/// vertex's cube or one of its 26 neighbours.
class ToleranceGrid {
 public:
  ToleranceGrid(const std::vector<Vec3>& vertices, const Bounds& bounds, double tol)
      : vertices_(vertices), min_(bounds.min), max_(bounds.max), tol_(tol) {
    entries_.reserve(vertices.size());
    for (std::size_t v = 0; v < vertices.size(); ++v) entries_.push_back({cell(vertices[v]), v});
    std::sort(entries_.begin(), entries_.end());
  }

  bool near(const Vec3& p) const {
    for (int i = 0; i < 3; ++i)
      if (!(p[i] >= min_[i] - tol_ && p[i] <= max_[i] + tol_)) return false;
    const Cell c = cell(p);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz)
          if (near_in({c[0] + dx, c[1] + dy, c[2] + dz}, p)) return true;
    return false;
  }

 private:
  struct Entry {
    Cell cell;
    std::size_t vertex;
    bool operator<(const Entry& o) const { return cell < o.cell; }
  };

  Cell cell(const Vec3& p) const {
    const Vec3 q = (p - min_) / tol_;
    return {static_cast<std::int64_t>(std::floor(q.x)), static_cast<std::int64_t>(std::floor(q.y)),
            static_cast<std::int64_t>(std::floor(q.z))};
  }

  bool near_in(const Cell& c, const Vec3& p) const {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), Entry{c, 0});
    for (; it != entries_.end() && it->cell == c; ++it)
      if (squared_norm(vertices_[it->vertex] - p) <= tol_ * tol_) return true;
    return false;
  }

  const std::vector<Vec3>& vertices_;
  Vec3 min_, max_;
  double tol_;
  std::vector<Entry> entries_;
};

}  // namespace

double used_input_fraction(const Mesh& mesh, const std::vector<Vec3>& points, double tolerance) {
  if (points.empty()) return 0.0;
  const std::vector<Vec3> vertices = referenced_positions(mesh);
  std::vector<std::uint8_t> hit(points.size(), 0);
  parallel_each(points.size(),
                [&](std::size_t i) { hit[i] = std::binary_search(vertices.begin(), vertices.end(), points[i], less_xyz); });
  std::size_t hits = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), std::uint8_t{1}));
  Bounds bounds;
  for (const Vec3& v : vertices) bounds.extend(v);
  const double tol = std::max(kRelativeTolerance * bounds.diagonal(), tolerance);
  if (hits < points.size() && tol > 0) {
    const ToleranceGrid grid(vertices, bounds, tol);
    parallel_each(points.size(), [&](std::size_t i) {
      if (!hit[i]) hit[i] = grid.near(points[i]);
    });
    hits = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), std::uint8_t{1}));
  }
  return static_cast<double>(hits) / static_cast<double>(points.size());
}

}  // namespace crust
