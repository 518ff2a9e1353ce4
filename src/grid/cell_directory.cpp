#include "grid/cell_directory.hpp"

#include <mutex>
#include <string>

#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>

#include "crust/atomic_file.hpp"
#include "crust/error.hpp"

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

void CellDirectory::save(const std::filesystem::path& path) const {
  AtomicOutput output(path);
  try {
    openvdb::io::File file(output.temp_path().string());
    file.write({trees_->first, trees_->count});
    file.close();
  } catch (const openvdb::Exception& e) {
    throw resource_error(path.string() + ": cannot write the cell directory (" + e.what() + ")");
  }
  output.commit();
}

}  // namespace crust::grid
