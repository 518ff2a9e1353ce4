// Internal: the counting sort of the grid build without random writes to the point file.
// Cells (by Morton rank) are grouped into buckets of consecutive ranks; records go through a
// small write buffer per bucket into the bucket's region of the file (sequential pwrites),
// and each bucket, small enough for memory, is then sorted into its cells (stable: records
// of a cell keep the source's order), buckets in parallel within the memory budget.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "io/positioned_file.hpp"

namespace crust::grid {

class BucketScatter {
 public:
  /// Writes records to `out` (record i at byte i * sizeof(GridRecord)). `first[r]` is the
  /// first record of the cell of rank r; first.back() is the record count.
  BucketScatter(const io::PositionedFile& out, std::span<const std::uint64_t> first, std::uint64_t budget);

  void add(std::uint32_t rank, const GridRecord& record) {
    Bucket& b = buckets_[bucket_of_[rank]];
    b.buffer.push_back(record);
    if (b.buffer.size() == kBuffer) flush(b);
  }
  /// Flushes the buffers and sorts every bucket into its cells. Throws crust::Error
  /// (resource) when the records added do not match the counts (the source changed).
  void finish(const std::function<std::uint32_t(const GridRecord&)>& rank_of);

  std::size_t bucket_count() const { return buckets_.size(); }

 private:
  static constexpr std::size_t kBuffer = 2048;
  struct Bucket {
    std::uint32_t first_rank = 0, end_rank = 0;
    std::uint64_t begin = 0, end = 0, cursor = 0;  // region [begin, end) of the file
    std::vector<GridRecord> buffer;
  };
  void flush(Bucket& b);

  const io::PositionedFile& out_;
  std::span<const std::uint64_t> first_;
  std::uint64_t budget_;
  std::uint64_t cap_ = 0;  // records per bucket (a bigger cell forms a bucket alone)
  std::vector<std::uint32_t> bucket_of_;  // by rank
  std::vector<Bucket> buckets_;
};

}  // namespace crust::grid
