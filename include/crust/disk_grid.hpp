// The disk-backed 3D grid of thesis section 7.1: points sorted into cubic cells, cells in
// Morton (Z-order) of their coordinates, records in a mapped file, a sparse cell directory.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include "crust/grid_params.hpp"
#include "crust/types.hpp"

namespace crust {


/// One point in the grid file: its position relative to the grid origin (the bbox centre)
/// and its index in the cloud the grid was built from.
struct GridRecord {
  float x, y, z;
  std::uint64_t index;
};

/// Owns `workdir/points.bin` (records in cell order, mapped read-only) and the cell directory
/// (an OpenVDB tree in memory, also saved as `workdir/cells.vdb`). Cell (i, j, k) covers
/// [min + i * cell_size, min + (i + 1) * cell_size) per axis, `min` the bbox minimum corner;
/// cells exist for 0 <= i < dims[0] etc. Queries are const and safe to run concurrently.
class DiskGrid {
 public:
  /// Two passes: count + bbox, then a counting sort of the points into cells written to
  /// `workdir` (which must exist). Throws crust::Error (resource) naming `workdir` on failure.
  static DiskGrid build(const PointCloud& cloud, const std::filesystem::path& workdir,
                        const GridParams& params = {});

  DiskGrid(DiskGrid&&) noexcept;
  DiskGrid& operator=(DiskGrid&&) noexcept;
  DiskGrid(const DiskGrid&) = delete;
  DiskGrid& operator=(const DiskGrid&) = delete;
  ~DiskGrid();  // unmaps the point file (the files stay in `workdir`)

  std::size_t size() const;
  double cell_size() const;
  Vec3 origin() const;                   // absolute origin (bbox centre)
  Vec3 min_corner() const;               // absolute corner of cell (0, 0, 0)
  std::array<int, 3> dims() const;       // cells per axis
  std::size_t cell_count() const;        // non-empty cells
  std::span<const GridRecord> cell(int i, int j, int k) const;  // empty for empty cells
  std::span<const GridRecord> records() const;                  // all, in cell order
  const GridRecord& record(std::size_t i) const;
  Vec3 position(const GridRecord& r) const;  // absolute double position

  /// Exact k nearest records of the absolute point q (indices into records()), nearest
  /// first, ties by index. The thesis's search extension: rings of cells around q's cell
  /// until k candidates are found and no unvisited cell can hold a closer point.
  std::vector<std::size_t> knn(const Vec3& q, std::size_t k) const;
  /// Records within distance r of q (inclusive), nearest first, ties by index.
  std::vector<std::size_t> radius_search(const Vec3& q, double r) const;

  const std::filesystem::path& point_file() const;

 private:
  struct Impl;
  explicit DiskGrid(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace crust
