// The sparse cell directory: cell coordinate -> (first record, record count), kept in two
// OpenVDB Int64 trees (first: background -1, count: background 0). Saved as one .vdb file.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "crust/util/types.hpp"

namespace crust::grid {

struct CellRange {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};

/// What else a saved grid needs to be opened again (stored as metadata of the .vdb file).
struct GridMeta {
  Vec3 origin;  // absolute
  Vec3 lo;      // corner of cell (0, 0, 0), relative to origin
  double cell = 1;
  std::array<int, 3> dims{1, 1, 1};
  std::uint64_t records = 0;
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
  /// Writes both trees and `meta` to `path` through crust::AtomicOutput. Throws crust::Error.
  void save(const std::filesystem::path& path, const GridMeta& meta) const;
  /// Reads a directory written by save(). Throws crust::Error (input) naming `path`.
  static CellDirectory load(const std::filesystem::path& path, GridMeta& meta);
  /// Bytes of memory the trees take.
  std::uint64_t memory_bytes() const;

 private:
  struct Trees;
  std::unique_ptr<Trees> trees_;
  std::size_t cells_ = 0;
};

}  // namespace crust::grid
