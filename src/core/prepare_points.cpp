// Recentring and exact-duplicate merging.
#include "crust/core/prepare_points.hpp"

#include <numeric>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "crust/util/error.hpp"
#include "crust/util/morton.hpp"

namespace crust {

PreparedPoints prepare_points(const PointCloud& cloud, const std::string& source) {
  const std::size_t n = cloud.positions.size();
  if (n == 0)
    throw input_error(source, cloud.dropped_nonfinite ? "no finite points (all " +
                                  std::to_string(cloud.dropped_nonfinite) + " records are NaN/Inf)"
                                                      : "no points");
  if (n > std::size_t(kNone) - 1) throw input_error(source, "more than 2^32-2 points: use decimation");
  Bounds bounds;
  for (const Vec3& p : cloud.positions) bounds.extend(p);

  std::vector<PointId> order(n);
  std::iota(order.begin(), order.end(), PointId{0});
  const auto& pos = cloud.positions;
  tbb::parallel_sort(order.begin(), order.end(), [&](PointId a, PointId b) {
    const Vec3 &p = pos[a], &q = pos[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  });
  // Keep the first occurrence in file order.
  std::vector<PointId> representative(n);
  for (std::size_t k = 0; k < n; ++k)
    representative[order[k]] = (k > 0 && pos[order[k]] == pos[order[k - 1]]) ? representative[order[k - 1]] : order[k];

  // The distinct points in Morton order: every later stage walks them (and the cells the
  // Delaunay makes of them) with far fewer cache misses than in file order.
  std::vector<std::uint64_t> code(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { code[i] = morton_code(pos[i], bounds); });
  tbb::parallel_sort(order.begin(), order.end(),
                     [&](PointId a, PointId b) { return code[a] != code[b] ? code[a] < code[b] : a < b; });

  PreparedPoints out;
  out.origin = bounds.centre();
  std::vector<PointId> new_id(n, kNone);
  for (const PointId i : order) {
    if (representative[i] != i) continue;
    new_id[i] = static_cast<PointId>(out.positions.size());
    out.positions.push_back(pos[i] - out.origin);
    out.input_index.push_back(cloud.input_index.empty() ? i : cloud.input_index[i]);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (representative[i] != i)
      out.duplicates.emplace_back(cloud.input_index.empty() ? i : cloud.input_index[i], new_id[representative[i]]);
  if (out.positions.size() < 4)
    throw input_error(source, "fewer than 4 distinct points (" + std::to_string(out.positions.size()) +
                                  " distinct of " + std::to_string(n) + ")");
  return out;
}

}  // namespace crust
