// The sparse cell directory: cell coordinate -> (first record, record count), kept in two
// OpenVDB Int64 trees (first: background -1, count: background 0). Saved as one .vdb file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

namespace crust::grid {

struct CellRange {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

class CellDirectory {
 public:
  CellDirectory();
  ~CellDirectory();
  CellDirectory(CellDirectory&&) noexcept;
  CellDirectory& operator=(CellDirectory&&) noexcept;

  void insert(int i, int j, int k, CellRange range);
  CellRange find(int i, int j, int k) const;  // count 0 for empty cells
  std::size_t cell_count() const { return cells_; }
  /// Writes both trees to `path` through crust::AtomicOutput. Throws crust::Error.
  void save(const std::filesystem::path& path) const;

 private:
  struct Trees;
  std::unique_ptr<Trees> trees_;
  std::size_t cells_ = 0;
};

}  // namespace crust::grid
