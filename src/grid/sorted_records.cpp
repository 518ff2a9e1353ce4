// A grid from records already in cell order (a rank's part of a grid, sent to it by the rank
// that holds the grid), and the geometry that makes such a part match the whole.
#include <string>
#include <utility>

#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "grid/grid_layout.hpp"

namespace crust {

namespace {

grid::Layout layout_of(const GridGeometry& g) {
  grid::Layout l;
  l.origin = g.origin;
  l.lo = g.lo;
  l.cell = g.cell;
  l.dims = g.dims;
  return l;
}

}  // namespace

std::uint64_t GridGeometry::code(const Vec3& rel) const { return layout_of(*this).code(rel); }
std::array<int, 3> GridGeometry::cell_of(const Vec3& rel) const { return layout_of(*this).of(rel); }

GridGeometry DiskGrid::geometry() const {
  return {impl_->layout.origin, impl_->layout.lo, impl_->layout.cell, impl_->layout.dims};
}

std::uint64_t DiskGrid::cell_code(const GridRecord& r) const { return impl_->layout.code(r); }

DiskGrid DiskGrid::from_sorted_records(const GridGeometry& geometry, const std::filesystem::path& workdir) {
  auto impl = std::make_unique<Impl>();
  impl->layout = layout_of(geometry);
  impl->point_file = workdir / "points.bin";
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(impl->point_file, ec);
  if (ec || bytes % sizeof(GridRecord) != 0)
    throw input_error(impl->point_file.string(), ec ? "cannot be read (" + ec.message() + ")"
                                                    : "holds " + std::to_string(bytes) + " bytes, not whole records");
  impl->map_records(bytes / sizeof(GridRecord));
  const std::span<const GridRecord> records = impl->records;
  std::size_t first = 0;
  while (first < records.size()) {
    const std::uint64_t code = impl->layout.code(records[first]);
    std::size_t last = first + 1;
    while (last < records.size() && impl->layout.code(records[last]) == code) ++last;
    if (last < records.size() && impl->layout.code(records[last]) < code)
      throw input_error(impl->point_file.string(), "record " + std::to_string(last) + " is out of cell order");
    const auto xyz = grid::cell_of_code(code);
    impl->directory.insert(xyz[0], xyz[1], xyz[2], grid::CellRange{first, last - first});
    first = last;
  }
  impl->directory.save(workdir / "cells.vdb", grid::GridMeta{impl->layout.origin, impl->layout.lo, impl->layout.cell,
                                                             impl->layout.dims, records.size()});
  return DiskGrid(std::move(impl));
}

}  // namespace crust
