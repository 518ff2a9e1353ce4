// DiskGrid's bricks: aligned nodes of the Morton order (octree nodes over the cell
// coordinates), split until each holds at most the requested number of records; and the
// halo of a brick: the records of the cells around it.
#include <algorithm>
#include <utility>
#include <vector>

#include "grid/grid_layout.hpp"

namespace crust {

using grid::Layout;

namespace {

struct BrickSplitter {
  const Layout* layout;
  std::span<const GridRecord> records;
  std::size_t max_points;
  std::vector<GridBrick> out;

  /// Records [first, last) are those of the node `prefix` at `level` (2^level cells a side).
  void split(std::uint64_t prefix, int level, std::size_t first, std::size_t last) {
    if (first == last) return;
    if (last - first <= max_points || level == 0) {
      GridBrick b;
      b.lo = grid::cell_of_code(prefix << (3 * level));
      const auto& dims = layout->dims;
      for (int a = 0; a < 3; ++a) b.hi[a] = std::min(b.lo[a] + (1 << level), dims[a]);
      b.first = first;
      b.last = last;
      out.push_back(b);
      return;
    }
    for (std::uint64_t child = 0; child < 8; ++child) {
      const std::uint64_t p = prefix * 8 + child;
      const std::uint64_t end_code = (p + 1) << (3 * (level - 1));
      const auto it = std::partition_point(
          records.begin() + static_cast<std::ptrdiff_t>(first),
          records.begin() + static_cast<std::ptrdiff_t>(last),
          [&](const GridRecord& r) { return layout->code(r) < end_code; });
      const auto end = static_cast<std::size_t>(it - records.begin());
      split(p, level - 1, first, end);
      first = end;
    }
  }
};

}  // namespace

std::vector<GridBrick> DiskGrid::bricks(std::size_t max_points) const {
  const Impl& g = *impl_;
  int level = 0;
  while ((1 << level) < std::max({g.layout.dims[0], g.layout.dims[1], g.layout.dims[2]})) ++level;
  BrickSplitter s{&g.layout, g.records, std::max<std::size_t>(max_points, 1), {}};
  s.split(0, level, 0, g.records.size());
  return std::move(s.out);
}

std::vector<std::size_t> DiskGrid::halo(const GridBrick& b, int width) const {
  const Impl& g = *impl_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;  // (first, count)
  std::array<int, 3> from{}, to{};
  for (int a = 0; a < 3; ++a) {
    from[a] = std::max(0, b.lo[a] - width);
    to[a] = std::min(g.layout.dims[a], b.hi[a] + width);
  }
  for (int i = from[0]; i < to[0]; ++i) {
    const bool in_i = i >= b.lo[0] && i < b.hi[0];
    for (int j = from[1]; j < to[1]; ++j) {
      const bool in_j = in_i && j >= b.lo[1] && j < b.hi[1];
      for (int k = from[2]; k < to[2]; ++k) {
        if (in_j && k >= b.lo[2] && k < b.hi[2]) {
          k = b.hi[2] - 1;  // skip the brick's own column
          continue;
        }
        const grid::CellRange c = g.directory.find(i, j, k);
        if (c.count > 0) ranges.emplace_back(c.first, c.count);
      }
    }
  }
  std::sort(ranges.begin(), ranges.end());
  std::vector<std::size_t> out;
  for (const auto& [first, count] : ranges) {
    for (std::uint64_t r = first; r < first + count; ++r) out.push_back(r);
  }
  return out;
}

}  // namespace crust
