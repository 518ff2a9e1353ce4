// DiskGrid::build: points streamed into Morton-ordered cells of a mapped point file, in
// three passes over the source (bounds; cell counts; records to their slots).
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/atomic_file.hpp"
#include "crust/error.hpp"
#include "crust/memory.hpp"
#include "grid/grid_layout.hpp"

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

double choose_cell_size(const DiskGrid::Scan& scan, const SourceSummary& s, const Vec3& origin,
                        const GridParams& params) {
  const Vec3 size = s.bounds.max - s.bounds.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  const double n = static_cast<double>(s.count);
  if (!(extent > 0)) return 1.0;
  if (params.points_per_cell == 0) {
    const double d = params.density > 0 ? params.density : GridParams{}.density;
    return extent / (std::cbrt(n) / d);
  }
  // Target occupancy: adjust the cell size from the measured mean of non-empty cells.
  const double target = static_cast<double>(params.points_per_cell);
  double cell = extent / std::cbrt(std::fmax(n / target, 1.0));
  for (int pass = 0; pass < 6; ++pass) {
    const Layout l = grid::make_layout(s.bounds, origin, cell);
    std::unordered_set<std::uint64_t> occupied;
    scan([&](const PointBatch& batch) {
      for (const Vec3& p : batch.positions) occupied.insert(l.code(grid::relative(p, origin)));
    });
    const double mean = n / static_cast<double>(occupied.size());
    if (std::fabs(mean / target - 1) < 0.15) break;
    cell = l.cell * std::cbrt(target / mean);
  }
  return cell;
}

void check_workdir(const fs::path& workdir) {
  std::error_code ec;
  if (!fs::is_directory(workdir, ec)) {
    throw resource_error(workdir.string() + ": the grid's work directory does not exist");
  }
}

/// Private bytes per occupied cell while building: the count map (node, bucket) and the
/// sorted code list, plus the directory's two trees.
constexpr std::uint64_t kBuildBytesPerCell = 96;

}  // namespace

DiskGrid DiskGrid::build(const Scan& scan, const fs::path& workdir, const GridParams& params) {
  check_workdir(workdir);
  auto impl = std::make_unique<Impl>();
  const SourceSummary summary = summarize(scan);  // pass 1
  const std::uint64_t n = summary.count;
  impl->origin = summary.bounds.centre();
  impl->layout = grid::make_layout(summary.bounds, impl->origin,
                                   choose_cell_size(scan, summary, impl->origin, params));
  const Layout& layout = impl->layout;

  // Pass 2: points per cell.
  std::unordered_map<std::uint64_t, std::uint64_t> slot;  // cell code -> count, then cursor
  scan([&](const PointBatch& batch) {
    for (const Vec3& p : batch.positions) ++slot[layout.code(grid::relative(p, impl->origin))];
  });
  const std::uint64_t budget = resolve_memory_budget(params.memory_budget);
  if (slot.size() * kBuildBytesPerCell > budget) {
    throw resource_error(workdir.string() + ": the grid's " + std::to_string(slot.size()) +
                         " cells need about " +
                         format_byte_size(slot.size() * kBuildBytesPerCell) +
                         ", more than grid.memory_budget = " + format_byte_size(budget) +
                         "; raise the budget or make the cells larger (grid.density, "
                         "grid.points_per_cell)");
  }
  std::vector<std::uint64_t> codes;
  codes.reserve(slot.size());
  for (const auto& entry : slot) codes.push_back(entry.first);
  std::sort(codes.begin(), codes.end());
  std::uint64_t next = 0;
  for (const std::uint64_t code : codes) {
    std::uint64_t& s = slot[code];
    const std::uint64_t count = std::exchange(s, next);
    const auto c = grid::cell_of_code(code);
    impl->directory.insert(c[0], c[1], c[2], grid::CellRange{next, count});
    next += count;
  }
  codes = {};

  // Pass 3: every record to the next slot of its cell.
  impl->point_file = workdir / "points.bin";
  try {
    AtomicOutput output(impl->point_file);
    {
      io::MappedFile out(output.temp_path(), io::MappedFile::Mode::create, n * sizeof(GridRecord));
      auto* records = static_cast<GridRecord*>(out.data());
      std::uint64_t written = 0;
      scan([&](const PointBatch& batch) {
        for (std::size_t i = 0; i < batch.positions.size(); ++i) {
          const Vec3 r = grid::relative(batch.positions[i], impl->origin);
          const auto it = slot.find(layout.code(r));
          if (it == slot.end() || written == n) {
            throw resource_error("the point source changed between passes");
          }
          records[it->second++] = GridRecord{static_cast<float>(r.x), static_cast<float>(r.y),
                                             static_cast<float>(r.z), batch.input_index[i]};
          ++written;
        }
      });
      if (written != n) throw resource_error("the point source changed between passes");
      out.close();
    }
    output.commit();
    slot = {};
    impl->map_records(n);
    impl->directory.save(workdir / "cells.vdb",
                         grid::GridMeta{impl->origin, layout.lo, layout.cell, layout.dims, n});
  } catch (const Error& e) {
    throw resource_error(workdir.string() + ": cannot write the grid (" + e.what() + ")");
  }
  return DiskGrid(std::move(impl));
}

DiskGrid DiskGrid::build(PointStream& stream, const fs::path& workdir, const GridParams& params) {
  return build([&](const PointStream::Visitor& visit) { stream.scan(visit); }, workdir, params);
}

DiskGrid DiskGrid::build(const PointCloud& cloud, const fs::path& workdir,
                         const GridParams& params) {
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
      workdir, params);
}

}  // namespace crust
