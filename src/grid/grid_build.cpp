// DiskGrid::build: points streamed into Morton-ordered cells of a mapped point file, in
// three passes over the source (bounds; cell counts; records to their slots).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/util/atomic_file.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "grid/bucket_scatter.hpp"
#include "grid/cell_choice.hpp"
#include "grid/grid_layout.hpp"
#include "io/positioned_file.hpp"
#include "io/text_scan.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;
using grid::Layout;

struct SourceSummary {
  Bounds bounds;
  std::uint64_t count = 0;
};

SourceSummary summarize(const DiskGrid::Scan& scan) {
  SourceSummary s;
  scan([&](const PointBatch& batch) {
    for (const Vec3& p : batch.positions) s.bounds.extend(p);
    s.count += batch.positions.size();
  });
  if (s.count == 0) s.bounds = Bounds{{0, 0, 0}, {0, 0, 0}};
  return s;
}

/// Whether `p` - `origin` fits the float32 coordinates of the outputs (NaN does not).
bool fits_float(const Vec3& p, const Vec3& origin) {
  constexpr double kMax = std::numeric_limits<float>::max();
  for (int a = 0; a < 3; ++a) {
    if (!(std::fabs(p[a] - origin[a]) <= kMax)) return false;
  }
  return true;
}

}  // namespace

void grid::check_float_range(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t count,
                             const Vec3& origin, const std::string& source) {
  if (count == 0 || (fits_float(bounds.min, origin) && fits_float(bounds.max, origin))) return;
  std::uint64_t beyond = 0, first = 0, largest = 0;
  double largest_abs = -1;
  scan([&](const PointBatch& batch) {
    for (std::size_t i = 0; i < batch.positions.size(); ++i) {
      const Vec3& p = batch.positions[i];
      const double a = std::fmax(std::fabs(p.x), std::fmax(std::fabs(p.y), std::fabs(p.z)));
      if (a > largest_abs) largest_abs = a, largest = batch.input_index[i];
      if (fits_float(p, origin)) continue;
      if (beyond++ == 0) first = batch.input_index[i];
    }
  });
  throw input_error(source, std::to_string(beyond) + " of " + std::to_string(count) +
                                " points have coordinates that exceed the float32 range (about 3.4e38) "
                                "relative to the bounding-box centre; the first is point " +
                                std::to_string(first) + " (0-based, in file order); the largest "
                                "coordinate, " + io::number_text(largest_abs) + " in magnitude, is point " +
                                std::to_string(largest) + "'s: remove such stray points");
}

void grid::check_extent(const Bounds& bounds, std::uint64_t count, const std::string& source) {
  const Vec3 size = bounds.max - bounds.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  if (count < 2 || extent == 0 || extent >= kMinExtent) return;
  throw input_error(source, "the points span only " + io::number_text(extent) +
                                " (the longest side of their bounding box), less than " + io::number_text(kMinExtent) +
                                ": their squared distances underflow; scale the coordinates (to metres, say)");
}

namespace {

void check_workdir(const fs::path& workdir) {
  std::error_code ec;
  if (!fs::is_directory(workdir, ec)) {
    throw resource_error(workdir.string() + ": the grid's work directory does not exist");
  }
}

void check_cell_budget(const fs::path& workdir, std::size_t cells, std::uint64_t budget) {
  if (cells * grid::kBuildBytesPerCell <= budget) return;
  throw resource_error(workdir.string() + ": the grid's " + std::to_string(cells) + " cells need about " +
                       format_byte_size(cells * grid::kBuildBytesPerCell) + ", more than grid.memory_budget = " +
                       format_byte_size(budget) +
                       "; raise the budget or make the cells larger (grid.density, grid.points_per_cell)");
}

}  // namespace

DiskGrid DiskGrid::build(const Scan& scan, const fs::path& workdir, const GridParams& params,
                         const std::string& source) {
  return build_grid(scan, nullptr, workdir, params, source);
}

DiskGrid DiskGrid::build_within(const Scan& scan, const Bounds& bounds, const fs::path& workdir,
                                const GridParams& params, const std::string& source) {
  return build_grid(scan, &bounds, workdir, params, source);
}

DiskGrid DiskGrid::build_grid(const Scan& scan, const Bounds* within, const fs::path& workdir,
                              const GridParams& params, const std::string& source) {
  check_workdir(workdir);
  auto impl = std::make_unique<Impl>();
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  SourceSummary summary = summarize(scan);  // pass 1
  if (within && summary.count > 0) summary.bounds = *within;
  spdlog::debug("grid: pass 1 (bounds) done at {:.3f} s", since());
  const std::uint64_t n = summary.count;
  const Vec3 origin = summary.bounds.centre();
  grid::check_float_range(scan, summary.bounds, summary.count, origin, source);
  grid::check_extent(summary.bounds, summary.count, source);
  grid::CellCounts counted = grid::choose_cells(scan, summary.bounds, n, origin, params);
  impl->layout = counted.layout;
  const Layout& layout = impl->layout;
  const grid::CellTable& table = counted.table;
  std::vector<std::uint64_t>& count = counted.count;
  spdlog::debug("grid: pass 2 (cell counts) done at {:.3f} s, {} private", since(), format_byte_size(current_private_bytes()));
  const std::uint64_t budget = resolve_memory_budget(params.memory_budget);
  const std::size_t cells = table.size();
  check_cell_budget(workdir, cells, budget);
  // Cells in Morton order: rank[cell number], first record of each rank.
  std::vector<std::uint32_t> by_rank(cells);
  for (std::uint32_t c = 0; c < cells; ++c) by_rank[c] = c;
  std::sort(by_rank.begin(), by_rank.end(),
            [&](std::uint32_t a, std::uint32_t b) { return table.codes()[a] < table.codes()[b]; });
  std::vector<std::uint32_t> rank(cells);
  std::vector<std::uint64_t> first(cells + 1, 0);
  for (std::uint32_t r = 0; r < cells; ++r) {
    const std::uint32_t c = by_rank[r];
    rank[c] = r;
    first[r + 1] = first[r] + count[c];
    const auto xyz = grid::cell_of_code(table.codes()[c]);
    impl->directory.insert(xyz[0], xyz[1], xyz[2], grid::CellRange{first[r], count[c]});
  }
  by_rank = {};
  count = {};
  spdlog::debug("grid: directory of {} cells done, {} private", cells, format_byte_size(current_private_bytes()));

  // Pass 3: records to their buckets (runs of cells), then each bucket sorted into cells.
  impl->point_file = workdir / "points.bin";
  try {
    AtomicOutput output(impl->point_file);
    {
      io::PositionedFile out(output.temp_path());
      grid::BucketScatter scatter(out, first, budget);
      std::vector<std::uint64_t> codes;
      std::vector<std::uint32_t> ranks;
      scan([&](const PointBatch& batch) {
        // The cells' ranks in parallel (prefetched lookups), then the records in order.
        grid::cell_codes(batch, layout, origin, codes);
        ranks.resize(codes.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, codes.size(), 4096), [&](const auto& range) {
          for (std::size_t i = range.begin(); i < range.end(); ++i) {
            if (i + grid::CellTable::kPrefetchAhead < range.end()) table.prefetch(codes[i + grid::CellTable::kPrefetchAhead]);
            const std::uint32_t c = table.find(codes[i]);
            ranks[i] = c == grid::CellTable::kMissing ? grid::CellTable::kMissing : rank[c];
          }
        });
        for (std::size_t i = 0; i < codes.size(); ++i) {
          if (ranks[i] == grid::CellTable::kMissing) throw resource_error("the point source changed between passes");
          const Vec3& p = batch.positions[i];
          scatter.add(ranks[i], GridRecord{p.x, p.y, p.z, batch.input_index[i]});
        }
      });
      spdlog::debug("grid: pass 3 records in {} buckets at {:.3f} s, {} private", scatter.bucket_count(), since(), format_byte_size(current_private_bytes()));
      scatter.finish([&](const GridRecord& r) { return rank[table.find(layout.code(r))]; });
      out.close();
    }
    spdlog::debug("grid: pass 3 (records) done at {:.3f} s", since());
    output.commit();
    impl->map_records(n);
    impl->directory.save(workdir / "cells.vdb",
                         grid::GridMeta{origin, layout.lo, layout.cell, layout.dims, n});
  } catch (const Error& e) {
    throw resource_error(workdir.string() + ": cannot write the grid (" + e.what() + ")");
  }
  return DiskGrid(std::move(impl));
}

DiskGrid DiskGrid::build(PointStream& stream, const fs::path& workdir, const GridParams& params) {
  return build([&](const PointStream::Visitor& visit) { stream.scan(visit); }, workdir, params,
               stream.path().string());
}

DiskGrid DiskGrid::build(const PointCloud& cloud, const fs::path& workdir,
                         const GridParams& params, const std::string& source) {
  const std::size_t n = cloud.positions.size();
  const bool indexed = cloud.input_index.size() == n;
  return build(
      [&](const PointStream::Visitor& visit) {
        std::vector<std::uint64_t> index;
        for (std::size_t first = 0; first < n; first += PointStream::kBatchSize) {
          const std::size_t count = std::min(PointStream::kBatchSize, n - first);
          std::span<const std::uint64_t> ids;
          if (indexed) {
            ids = std::span(cloud.input_index).subspan(first, count);
          } else {
            index.resize(count);
            for (std::size_t i = 0; i < count; ++i) index[i] = first + i;
            ids = index;
          }
          visit(PointBatch{std::span(cloud.positions).subspan(first, count), ids});
        }
      },
      workdir, params, source);
}

}  // namespace crust
