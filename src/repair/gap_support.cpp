// Hole filling's sampling-gap test: a patch is kept only where the points say there is surface.
#include "repair/gap_support.hpp"

#include "mesh/fold_test.hpp"
#include "repair/hole_limits.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace crust::detail {
namespace {

constexpr std::int64_t kCellBits = 21;  // per axis: 2^21 cells, wrapped beyond

}  // namespace

PointLookup::PointLookup(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
  if (points.empty() || !(cell_ > 0)) return;
  low_ = points[0];
  for (const Vec3& p : points) low_ = {std::min(low_.x, p.x), std::min(low_.y, p.y), std::min(low_.z, p.z)};
  std::vector<std::uint64_t> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 q = (points[i] - low_) / cell_;
    keys[i] = key(static_cast<std::int64_t>(q.x), static_cast<std::int64_t>(q.y), static_cast<std::int64_t>(q.z));
  }
  ids_.resize(points.size());
  std::iota(ids_.begin(), ids_.end(), PointId{0});
  std::sort(ids_.begin(), ids_.end(), [&](PointId a, PointId b) { return keys[a] < keys[b]; });
  keys_.resize(points.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) keys_[i] = keys[ids_[i]];
}

std::uint64_t PointLookup::key(std::int64_t i, std::int64_t j, std::int64_t k) const {
  constexpr std::uint64_t mask = (std::uint64_t{1} << kCellBits) - 1;
  return (static_cast<std::uint64_t>(i) & mask) << (2 * kCellBits) |
         (static_cast<std::uint64_t>(j) & mask) << kCellBits | (static_cast<std::uint64_t>(k) & mask);
}

bool PointLookup::any_within(const Vec3& x, double r) const {
  if (keys_.empty()) return false;
  const Vec3 q = (x - low_) / cell_;
  const double reach = r / cell_;
  const auto lo = [](double v) { return static_cast<std::int64_t>(std::floor(v)); };
  for (std::int64_t i = lo(q.x - reach); i <= lo(q.x + reach); ++i)
    for (std::int64_t j = lo(q.y - reach); j <= lo(q.y + reach); ++j)
      for (std::int64_t k = lo(q.z - reach); k <= lo(q.z + reach); ++k) {
        const std::uint64_t c = key(i, j, k);
        const auto first = std::lower_bound(keys_.begin(), keys_.end(), c);
        for (auto it = first; it != keys_.end() && *it == c; ++it)
          if (norm(points_[ids_[static_cast<std::size_t>(it - keys_.begin())]] - x) <= r) return true;
      }
  return false;
}

double typical_edge_length(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles) {
  if (triangles.empty()) return 0;
  const std::size_t step = std::max<std::size_t>(1, triangles.size() / 4096);
  std::vector<double> lengths;
  for (std::size_t t = 0; t < triangles.size(); t += step)
    lengths.push_back(norm(points[triangles[t][1]] - points[triangles[t][0]]));
  const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return *mid;
}

bool patch_supported(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                     const PointLookup& lookup, double radius) {
  for (std::size_t t = first; t < triangles.size(); ++t) {
    const Vec3 &a = points[triangles[t][0]], &b = points[triangles[t][1]], &c = points[triangles[t][2]];
    for (const Vec3& x : {(a + b + c) / 3.0, (a + b) / 2.0, (b + c) / 2.0, (c + a) / 2.0})
      if (!lookup.any_within(x, radius)) return false;
  }
  return true;
}

bool faces_like_its_corners(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                            const VertexTriangles& vt) {
  const auto normal = [&](const Triangle& t) { return triangle_normal_of(points, t); };
  const auto vertex_normal = [&](PointId v) {
    Vec3 n{0, 0, 0};
    for (const FaceId f : vt.of(v)) n += normalized(normal(triangles[f]));
    return n;
  };
  double agreeing = 0, total = 0;
  for (std::size_t f = first; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    const Vec3 n = normal(t);
    total += norm(n);
    if (dot(n, vertex_normal(t[0]) + vertex_normal(t[1]) + vertex_normal(t[2])) > 0) agreeing += norm(n);
  }
  return agreeing > 0.25 * total;
}

bool gap_patch_supported(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                         const VertexTriangles& vt, const std::vector<PointId>& loop, double support,
                         std::optional<PointLookup>& lookup) {
  if (!faces_like_its_corners(points, triangles, first, vt)) return false;
  if (!lookup) lookup.emplace(points, 2 * typical_edge_length(points, triangles));
  return patch_supported(points, triangles, first, *lookup, support * local_edge_length(points, triangles, vt, loop));
}

}  // namespace crust::detail
