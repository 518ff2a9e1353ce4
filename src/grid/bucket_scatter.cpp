#include "grid/bucket_scatter.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "crust/util/error.hpp"

namespace crust::grid {

namespace {

[[noreturn]] void changed() { throw resource_error("the point source changed between passes"); }

}  // namespace

BucketScatter::BucketScatter(const io::PositionedFile& out, std::span<const std::uint64_t> first,
                             std::uint64_t budget)
    : out_(out), first_(first), budget_(budget) {
  const std::uint64_t n = first.empty() ? 0 : first.back();
  const std::uint64_t threads = static_cast<std::uint64_t>(tbb::info::default_concurrency());
  // A bucket's sort holds it twice: a quarter of the budget for those in flight.
  const std::uint64_t affordable = std::max<std::uint64_t>(4096, budget / 8 / threads / sizeof(GridRecord));
  cap_ = std::min(std::max<std::uint64_t>(n / 256, 1 << 16), affordable);
  const std::size_t cells = first.empty() ? 0 : first.size() - 1;
  bucket_of_.resize(cells);
  for (std::uint32_t r = 0; r < cells;) {
    Bucket b;
    b.first_rank = r;
    b.begin = b.cursor = first[r];
    do {
      bucket_of_[r] = static_cast<std::uint32_t>(buckets_.size());
      ++r;
    } while (r < cells && first[r + 1] - b.begin <= cap_);
    b.end_rank = r;
    b.end = first[r];
    b.buffer.reserve(kBuffer);
    buckets_.push_back(std::move(b));
  }
}

void BucketScatter::flush(Bucket& b) {
  if (b.cursor + b.buffer.size() > b.end) changed();
  out_.write_at(b.buffer.data(), b.buffer.size() * sizeof(GridRecord), b.cursor * sizeof(GridRecord));
  b.cursor += b.buffer.size();
  b.buffer.clear();
}

void BucketScatter::finish(const std::function<std::uint32_t(const GridRecord&)>& rank_of) {
  for (Bucket& b : buckets_) {
    flush(b);
    b.buffer = {};
    if (b.cursor != b.end) changed();
  }
  std::uint64_t biggest = 1;
  for (const Bucket& b : buckets_) biggest = std::max(biggest, b.end - b.begin);
  const int in_flight = static_cast<int>(std::clamp<std::uint64_t>(
      budget_ / 4 / std::max<std::uint64_t>(1, 2 * biggest * sizeof(GridRecord)), 1,
      static_cast<std::uint64_t>(tbb::info::default_concurrency())));
  tbb::task_arena arena(in_flight);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, buckets_.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          std::vector<GridRecord> copy, sorted;
          std::vector<std::uint64_t> cursor;
          for (std::size_t i = range.begin(); i != range.end(); ++i) {
            const Bucket& b = buckets_[i];
            if (b.end_rank - b.first_rank == 1) continue;  // one cell: already in place
            const std::size_t size = b.end - b.begin;
            copy.resize(size);
            sorted.resize(size);
            out_.read_at(copy.data(), size * sizeof(GridRecord), b.begin * sizeof(GridRecord));
            cursor.assign(first_.begin() + b.first_rank, first_.begin() + b.end_rank);
            for (const GridRecord& r : copy) {
              const std::uint32_t rank = rank_of(r);
              if (rank < b.first_rank || rank >= b.end_rank) changed();
              sorted[cursor[rank - b.first_rank]++ - b.begin] = r;
            }
            out_.write_at(sorted.data(), size * sizeof(GridRecord), b.begin * sizeof(GridRecord));
          }
        },
        tbb::simple_partitioner());
  });
}

}  // namespace crust::grid
