// The disk-backed 3D grid of thesis section 7.1: points sorted into cubic cells, cells in
// Morton (Z-order) of their coordinates, records in a mapped file, a sparse cell directory.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "crust/grid/grid_params.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/util/types.hpp"

namespace crust {


/// One point in the grid file: its absolute position, exactly as read (doubles: float32
/// relative to the bounding-box centre merged distinct points of a scan whose extent is 1e6
/// times its spacing, and could not hold coordinates near 1e-310), and its index in the
/// cloud the grid was built from.
struct GridRecord {
  double x, y, z;
  std::uint64_t index;
  Vec3 position() const { return {x, y, z}; }
};

/// The cells of a grid exactly as its records use them: cells are found from positions
/// relative to `origin` (`record.position() - origin`), cell (0, 0, 0) starts at `lo`
/// (relative), cells are `cell` wide, `dims` per axis. A rank of an MPI job builds its part of a grid with the same geometry.
struct GridGeometry {
  Vec3 origin, lo;
  double cell = 1;
  std::array<int, 3> dims{1, 1, 1};
  /// The Morton code of the cell of an origin-relative position (clamped into the grid).
  std::uint64_t code(const Vec3& rel) const;
  std::array<int, 3> cell_of(const Vec3& rel) const;
};

/// A block of cells [lo, hi) per axis that is one aligned node of the Morton order, so its
/// records are the contiguous range [first, last) of the point file.
struct GridBrick {
  std::array<int, 3> lo{}, hi{};
  std::size_t first = 0, last = 0;
  std::size_t size() const { return last - first; }
};

/// Owns `workdir/points.bin` (records in cell order, mapped read-only) and the cell directory
/// (an OpenVDB tree in memory, also saved as `workdir/cells.vdb`). Cell (i, j, k) covers
/// [min + i * cell_size, min + (i + 1) * cell_size) per axis, `min` the bbox minimum corner;
/// cells exist for 0 <= i < dims[0] etc. Queries are const and safe to run concurrently.
class DiskGrid {
 public:
  /// One pass over a point source: `scan(visit)` must call visit with every batch, the same
  /// batches on every call.
  using Scan = std::function<void(const PointStream::Visitor& visit)>;

  /// Streams the points into cells: pass 1 counts and bounds them, pass 2 counts the points
  /// of each cell (after the cell size is chosen, with extra counting passes for
  /// `points_per_cell`), pass 3 writes every record to its cell's slot of the point file
  /// (a counting sort). Private memory: the cell counts and the directory, checked against
  /// the budget. Records keep the source's input_index. `workdir` must exist. Throws
  /// crust::Error (resource) naming `workdir`, or the stream's input errors, or (input)
  /// naming `source` when points lie beyond the float32 range relative to the bounding-box
  /// centre (no output could hold them).
  static DiskGrid build(const Scan& scan, const std::filesystem::path& workdir,
                        const GridParams& params = {}, const std::string& source = "the points");
  /// As build, with the cells of the points in `bounds` (which hold every point of `scan`)
  /// instead of the points' own bounding box: a rank's part of a larger set of points gets
  /// the cells, the origin and the records that the whole set would get.
  static DiskGrid build_within(const Scan& scan, const Bounds& bounds, const std::filesystem::path& workdir,
                               const GridParams& params, const std::string& source = "the points");
  /// Takes `workdir`/points.bin as written, records already in cell order (by the Morton
  /// code of `geometry`'s cells), and builds its cell directory: a rank's part of a grid
  /// from the records that grid sent it. Throws crust::Error (input) naming the file when
  /// its size is not whole records or a record is out of cell order.
  static DiskGrid from_sorted_records(const GridGeometry& geometry, const std::filesystem::path& workdir);
  /// The stream's path is the `source` of the messages.
  static DiskGrid build(PointStream& stream, const std::filesystem::path& workdir,
                        const GridParams& params = {});
  /// From points in memory; record indices are cloud.input_index (or 0..n-1 when empty).
  static DiskGrid build(const PointCloud& cloud, const std::filesystem::path& workdir,
                        const GridParams& params = {}, const std::string& source = "the points");
  /// Opens a grid built earlier in `workdir` (points.bin + cells.vdb). Throws crust::Error
  /// (input) naming the file that is missing or does not match.
  static DiskGrid open(const std::filesystem::path& workdir);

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
  GridGeometry geometry() const;
  std::uint64_t cell_code(const GridRecord& r) const;  // the Morton code of its cell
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
  /// Bytes of private memory the cell directory takes.
  std::uint64_t directory_bytes() const;

  /// Splits the occupied cells into bricks of at most `max_points` records (a single cell
  /// may hold more; it is never split), in Morton order. Every record is in one brick.
  std::vector<GridBrick> bricks(std::size_t max_points) const;
  /// Records of the cells within `width` cells of the brick (outside it), in file order.
  std::vector<std::size_t> halo(const GridBrick& brick, int width) const;

 private:
  struct Impl;
  explicit DiskGrid(std::unique_ptr<Impl> impl);
  static DiskGrid build_grid(const Scan& scan, const Bounds* within, const std::filesystem::path& workdir,
                             const GridParams& params, const std::string& source);
  std::unique_ptr<Impl> impl_;
};

}  // namespace crust
