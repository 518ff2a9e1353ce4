#include "grid/cell_directory.hpp"

#include <mutex>
#include <string>

#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>

#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"

namespace crust::grid {

namespace {

void initialize_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

}  // namespace

struct CellDirectory::Trees {
  openvdb::Int64Grid::Ptr first = openvdb::Int64Grid::create(-1);
  openvdb::Int64Grid::Ptr count = openvdb::Int64Grid::create(0);
};

CellDirectory::CellDirectory() {
  initialize_openvdb();
  trees_ = std::make_unique<Trees>();
  trees_->first->setName("first");
  trees_->count->setName("count");
}
CellDirectory::~CellDirectory() = default;
CellDirectory::CellDirectory(CellDirectory&&) noexcept = default;
CellDirectory& CellDirectory::operator=(CellDirectory&&) noexcept = default;

void CellDirectory::insert(int i, int j, int k, CellRange range) {
  const openvdb::Coord c(i, j, k);
  trees_->first->tree().setValue(c, static_cast<std::int64_t>(range.first));
  trees_->count->tree().setValue(c, static_cast<std::int64_t>(range.count));
  ++cells_;
}

CellRange CellDirectory::find(int i, int j, int k) const {
  const openvdb::Coord c(i, j, k);
  const std::int64_t count = trees_->count->tree().getValue(c);
  if (count <= 0) return {};
  return {static_cast<std::uint64_t>(trees_->first->tree().getValue(c)),
          static_cast<std::uint64_t>(count)};
}

void CellDirectory::save(const std::filesystem::path& path, const GridMeta& meta) const {
  AtomicOutput output(path);
  try {
    openvdb::Int64Grid& first = *trees_->first;
    first.insertMeta("crust_origin", openvdb::Vec3DMetadata({meta.origin.x, meta.origin.y, meta.origin.z}));
    first.insertMeta("crust_lo", openvdb::Vec3DMetadata({meta.lo.x, meta.lo.y, meta.lo.z}));
    first.insertMeta("crust_cell", openvdb::DoubleMetadata(meta.cell));
    first.insertMeta("crust_dims", openvdb::Vec3IMetadata({meta.dims[0], meta.dims[1], meta.dims[2]}));
    first.insertMeta("crust_records", openvdb::Int64Metadata(static_cast<std::int64_t>(meta.records)));
    openvdb::io::File file(output.temp_path().string());
    file.write({trees_->first, trees_->count});
    file.close();
  } catch (const openvdb::Exception& e) {
    throw resource_error(path.string() + ": cannot write the cell directory (" + e.what() + ")");
  }
  output.commit();
}

CellDirectory CellDirectory::load(const std::filesystem::path& path, GridMeta& meta) {
  CellDirectory d;
  try {
    openvdb::io::File file(path.string());
    file.open(false);  // no delayed loading: the file may be replaced later
    auto first = openvdb::gridPtrCast<openvdb::Int64Grid>(file.readGrid("first"));
    auto count = openvdb::gridPtrCast<openvdb::Int64Grid>(file.readGrid("count"));
    file.close();
    if (!first || !count) throw openvdb::IoError("the 'first' or 'count' tree is missing");
    const auto o = first->metaValue<openvdb::Vec3d>("crust_origin");
    const auto lo = first->metaValue<openvdb::Vec3d>("crust_lo");
    const auto dims = first->metaValue<openvdb::Vec3i>("crust_dims");
    meta.origin = {o[0], o[1], o[2]};
    meta.lo = {lo[0], lo[1], lo[2]};
    meta.cell = first->metaValue<double>("crust_cell");
    meta.dims = {dims[0], dims[1], dims[2]};
    meta.records = static_cast<std::uint64_t>(first->metaValue<std::int64_t>("crust_records"));
    d.trees_->first = first;
    d.trees_->count = count;
    d.cells_ = static_cast<std::size_t>(count->tree().activeVoxelCount());
  } catch (const openvdb::Exception& e) {
    throw input_error(path.string(), std::string("not a crust cell directory: ") + e.what());
  }
  return d;
}

std::uint64_t CellDirectory::memory_bytes() const {
  return trees_->first->memUsage() + trees_->count->memUsage();
}

}  // namespace crust::grid
