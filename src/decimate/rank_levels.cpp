#include "decimate/rank_levels.hpp"

#include "decimate/level_steps.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

#include "crust/util/error.hpp"
#include "grid/grid_layout.hpp"
#include "io/mapped_file.hpp"

namespace crust::decimation {

namespace {

namespace fs = std::filesystem;

/// The owned records: those of the cells in this rank's Morton range (contiguous: records
/// are in cell order).
void find_owned(RankLevel& l) {
  const DiskGrid& g = *l.grid;
  const std::span<const GridRecord> records = g.records();
  const auto first_at = [&](std::uint64_t code) {
    return static_cast<std::size_t>(
        std::partition_point(records.begin(), records.end(), [&](const GridRecord& r) { return g.cell_code(r) < code; }) -
        records.begin());
  };
  const auto me = static_cast<std::size_t>(dist::ranks().rank);
  l.own_first = first_at(l.cuts.cuts[me]);
  l.own_last = me + 2 == l.cuts.cuts.size() ? records.size() : first_at(l.cuts.cuts[me + 1]);
}

bool same_cells(const GridGeometry& a, const GridGeometry& b) {
  return a.origin.x == b.origin.x && a.origin.y == b.origin.y && a.origin.z == b.origin.z && a.lo.x == b.lo.x &&
         a.lo.y == b.lo.y && a.lo.z == b.lo.z && a.cell == b.cell && a.dims == b.dims;
}

/// The first level: rank 0's records, or every rank's part of them, each carrying its record
/// number (its node) instead of its file index, which the decimation does not use.
void distribute_first(const LevelSource& s, bool parts, RankLevel& l, const fs::path& dir, std::uint64_t per_round) {
  io::PositionedFile out(dir / "points.bin");
  const DiskGrid* from = parts ? &s.part->grid : s.grid;
  const std::uint64_t first = parts ? s.part->first : 0;
  route_items<GridRecord>(
      from ? from->size() : 0, per_round,
      [&](std::uint64_t i) {
        GridRecord r = from->record(i);
        r.index = first + i;
        return r;
      },
      [&](std::uint64_t i, std::vector<int>& dest) {
        const GridRecord& r = from->record(i);
        destinations(s.geometry, l.cuts, s.geometry.cell_of(r.position() - s.geometry.origin), l.width, dest);
      },
      out);
  out.close();
  l.grid.emplace(DiskGrid::from_sorted_records(s.geometry, dir));
  l.node.resize(l.grid->size());
  for (std::size_t r = 0; r < l.node.size(); ++r) l.node[r] = l.grid->record(r).index;
  l.weight.assign(l.grid->size(), 1);
}

/// A later level: the points of every rank's level file, sorted into this rank's cells by
/// build_within (records numbered by arrival, which is the level's order).
void distribute_later(const LevelSource& s, RankLevel& l, const fs::path& dir, std::uint64_t per_round) {
  const fs::path arrived_file = dir / "arrived.bin";
  {
    const io::MappedFile source = s.count > 0 ? io::MappedFile(s.file) : io::MappedFile();
    const auto* pts = static_cast<const RankPoint*>(source.data());
    io::PositionedFile out(arrived_file);
    route_items<RankPoint>(
        s.count, per_round, [&](std::uint64_t i) { return pts[i]; },
        [&](std::uint64_t i, std::vector<int>& dest) {
          const Vec3 rel = grid::relative({pts[i].x, pts[i].y, pts[i].z}, s.geometry.origin);
          destinations(s.geometry, l.cuts, s.geometry.cell_of(rel), l.width, dest);
        },
        out);
    out.close();
  }
  std::error_code ec;
  const std::uint64_t n = fs::file_size(arrived_file, ec) / sizeof(RankPoint);
  const io::MappedFile arrived = n > 0 ? io::MappedFile(arrived_file) : io::MappedFile();
  const auto* pts = static_cast<const RankPoint*>(arrived.data());
  const DiskGrid::Scan scan = [&](const PointStream::Visitor& visit) {
    std::vector<Vec3> pos;
    std::vector<std::uint64_t> ids;
    for (std::uint64_t first = 0; first < n; first += PointStream::kBatchSize) {
      const std::uint64_t count = std::min<std::uint64_t>(PointStream::kBatchSize, n - first);
      pos.resize(count);
      ids.resize(count);
      for (std::uint64_t i = 0; i < count; ++i) pos[i] = {pts[first + i].x, pts[first + i].y, pts[first + i].z}, ids[i] = first + i;
      visit(PointBatch{pos, ids});
    }
  };
  l.grid.emplace(DiskGrid::build_within(scan, s.bounds, dir, s.params, dir.string()));
  l.node.resize(l.grid->size());
  l.weight.resize(l.grid->size());
  for (std::size_t r = 0; r < l.node.size(); ++r) {
    const RankPoint& p = pts[l.grid->record(r).index];
    l.node[r] = p.node;
    l.weight[r] = p.weight;
  }
  fs::remove(arrived_file, ec);
}

}  // namespace

GridGeometry level_geometry(const Bounds& bounds, double cell) {
  const Vec3 origin = bounds.centre();
  const Vec3 size = bounds.max - bounds.min;
  const bool flat = !(std::fmax(size.x, std::fmax(size.y, size.z)) > 0);  // as grid::choose_cells
  const grid::Layout l = grid::make_layout(bounds, origin, flat ? 1.0 : cell);
  return {origin, l.lo, l.cell, l.dims};
}

RankLevel distribute_level(const LevelSource& s, int width, const fs::path& dir, std::uint64_t per_round) {
  fresh_level_directory(dir);
  RankLevel l;
  l.width = width;
  l.geometry = s.geometry;
  CodeHistogram histogram(s.geometry);
  bool parts = s.part != nullptr;  // rank 0's choice
  if (s.first) {
    dist::broadcast_value(parts);
    if (parts && !s.part) throw std::logic_error("rank 0 takes the first level from the grid's parts: this rank has none");
    const DiskGrid* from = parts ? &s.part->grid : s.grid;
    if (from)
      for (const GridRecord& r : from->records()) histogram.add(from->cell_code(r));
  } else if (s.count > 0) {
    const io::MappedFile source(s.file);
    const auto* pts = static_cast<const RankPoint*>(source.data());
    for (std::uint64_t i = 0; i < s.count; ++i)
      histogram.add(s.geometry.code(grid::relative({pts[i].x, pts[i].y, pts[i].z}, s.geometry.origin)));
  }
  l.cuts = histogram.cuts(dist::ranks().size);
  if (s.first) {
    distribute_first(s, parts, l, dir, per_round);
  } else {
    distribute_later(s, l, dir, per_round);
  }
  if (l.grid->size() > 0 && !same_cells(l.grid->geometry(), s.geometry))
    throw std::logic_error("a rank's part of a decimation level got other cells than the whole level");
  find_owned(l);
  return l;
}

}  // namespace crust::decimation
