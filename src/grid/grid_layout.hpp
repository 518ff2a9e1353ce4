// Internal: the geometry of the grid's cells and the state DiskGrid owns, shared by the
// build, the queries and the brick iteration.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>

#include "crust/grid/disk_grid.hpp"
#include "crust/util/morton.hpp"
#include "grid/cell_directory.hpp"
#include "io/mapped_file.hpp"

namespace crust::grid {

inline constexpr int kMaxDim = 1 << 21;  // Morton codes interleave 21 bits per axis

/// Inverse of morton_code's spread: the bits of one axis.
inline std::uint32_t compact(std::uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v | v >> 2) & 0x10c30c30c30c30c3ULL;
  v = (v | v >> 4) & 0x100f00f00f00f00fULL;
  v = (v | v >> 8) & 0x1f0000ff0000ffULL;
  v = (v | v >> 16) & 0x1f00000000ffffULL;
  v = (v | v >> 32) & 0x1fffffULL;
  return static_cast<std::uint32_t>(v);
}

inline std::array<int, 3> cell_of_code(std::uint64_t code) {
  return {static_cast<int>(compact(code)), static_cast<int>(compact(code >> 1)),
          static_cast<int>(compact(code >> 2))};
}

/// Cell geometry (all in origin-relative doubles).
struct Layout {
  Vec3 origin;  // absolute: the records' positions are found in cells relative to it
  Vec3 lo;      // corner of cell (0, 0, 0) relative to the origin
  double cell = 1;
  std::array<int, 3> dims{1, 1, 1};

  std::int64_t raw(double v, int axis) const {
    return static_cast<std::int64_t>(std::floor((v - lo[axis]) / cell));
  }
  int clamped(double v, int axis) const {
    return static_cast<int>(std::clamp<std::int64_t>(raw(v, axis), 0, dims[axis] - 1));
  }
  std::array<int, 3> of(const Vec3& rel) const {
    return {clamped(rel.x, 0), clamped(rel.y, 1), clamped(rel.z, 2)};
  }
  /// Morton code of the cell holding the origin-relative point `rel`.
  std::uint64_t code(const Vec3& rel) const {
    const auto c = of(rel);
    return morton_code(static_cast<std::uint32_t>(c[0]), static_cast<std::uint32_t>(c[1]),
                       static_cast<std::uint32_t>(c[2]));
  }
  std::uint64_t code(const GridRecord& r) const { return code(r.position() - origin); }
};

/// The layout for points in `b` (absolute) with cells of (at least) `cell`.
inline Layout make_layout(const Bounds& b, const Vec3& origin, double cell) {
  Layout l;
  l.origin = origin;
  l.lo = b.min - origin;
  const Vec3 size = b.max - b.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  l.cell = extent > 0 ? std::fmax(cell, extent / (kMaxDim - 2)) : 1.0;
  for (int a = 0; a < 3; ++a) {
    l.dims[a] = static_cast<int>(std::min<double>(std::floor(size[a] / l.cell) + 1, kMaxDim));
  }
  return l;
}

/// `p` relative to `origin`: what every cell lookup of a point or a record starts from, so
/// that a point's cell is the same at every pass, on every rank.
inline Vec3 relative(const Vec3& p, const Vec3& origin) { return p - origin; }

}  // namespace crust::grid

namespace crust {

struct DiskGrid::Impl {
  grid::Layout layout;  // with the origin
  std::filesystem::path point_file;
  io::MappedFile map;
  std::span<const GridRecord> records;
  grid::CellDirectory directory;

  std::span<const GridRecord> cell(int i, int j, int k) const {
    const grid::CellRange c = directory.find(i, j, k);
    return records.subspan(c.first, c.count);
  }
  /// Maps `point_file` read-only for random access (the records of `count` points).
  void map_records(std::uint64_t count);
};

}  // namespace crust
