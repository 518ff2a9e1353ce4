// DiskGrid: accessors and reopening a grid saved in a work directory.
#include "crust/grid/disk_grid.hpp"

#include <string>
#include <system_error>
#include <utility>

#include "crust/util/error.hpp"
#include "grid/grid_layout.hpp"

namespace crust {

namespace fs = std::filesystem;

void DiskGrid::Impl::map_records(std::uint64_t count) {
  if (count == 0) {
    records = {};
    return;
  }
  map = io::MappedFile(point_file);
  if (map.size() != count * sizeof(GridRecord)) {
    throw input_error(point_file.string(),
                      "holds " + std::to_string(map.size()) + " bytes, the cell directory expects " +
                          std::to_string(count) + " records of " +
                          std::to_string(sizeof(GridRecord)) + " bytes");
  }
  map.advise(io::MappedFile::Advice::random);
  records = {static_cast<const GridRecord*>(map.data()), static_cast<std::size_t>(count)};
}

DiskGrid::DiskGrid(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DiskGrid::DiskGrid(DiskGrid&&) noexcept = default;
DiskGrid& DiskGrid::operator=(DiskGrid&&) noexcept = default;
DiskGrid::~DiskGrid() = default;

DiskGrid DiskGrid::open(const fs::path& workdir) {
  auto impl = std::make_unique<Impl>();
  const fs::path cells = workdir / "cells.vdb";
  impl->point_file = workdir / "points.bin";
  std::error_code ec;
  for (const fs::path& f : {cells, impl->point_file}) {
    if (!fs::is_regular_file(f, ec)) throw input_error(f.string(), "no grid file here");
  }
  grid::GridMeta meta;
  impl->directory = grid::CellDirectory::load(cells, meta);
  impl->layout.origin = meta.origin;
  impl->layout.lo = meta.lo;
  impl->layout.cell = meta.cell;
  impl->layout.dims = meta.dims;
  try {
    impl->map_records(meta.records);
  } catch (const Error& e) {
    if (e.kind() == Error::Kind::input) throw;
    throw input_error(impl->point_file.string(), e.what());
  }
  return DiskGrid(std::move(impl));
}

std::size_t DiskGrid::size() const { return impl_->records.size(); }
double DiskGrid::cell_size() const { return impl_->layout.cell; }
Vec3 DiskGrid::origin() const { return impl_->layout.origin; }
Vec3 DiskGrid::min_corner() const { return impl_->layout.origin + impl_->layout.lo; }
std::array<int, 3> DiskGrid::dims() const { return impl_->layout.dims; }
std::size_t DiskGrid::cell_count() const { return impl_->directory.cell_count(); }
std::span<const GridRecord> DiskGrid::records() const { return impl_->records; }
const GridRecord& DiskGrid::record(std::size_t i) const { return impl_->records[i]; }
const fs::path& DiskGrid::point_file() const { return impl_->point_file; }
Vec3 DiskGrid::position(const GridRecord& r) const { return r.position(); }
std::uint64_t DiskGrid::directory_bytes() const { return impl_->directory.memory_bytes(); }

std::span<const GridRecord> DiskGrid::cell(int i, int j, int k) const {
  const auto& d = impl_->layout.dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) return {};
  return impl_->cell(i, j, k);
}

}  // namespace crust
