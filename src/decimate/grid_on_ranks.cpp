// The input grid built by every rank from its own share of the file: the share staged once,
// the cell size from censuses summed over the ranks, the points routed to the owners of
// their cells, each rank's part sorted there, the parts gathered on rank 0 in rank order.
#include "crust/decimate/grid_on_ranks.hpp"

#include <algorithm>
#include <optional>
#include <array>
#include <chrono>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "decimate/rank_levels.hpp"
#include "decimate/rank_partition.hpp"
#include "grid/cell_choice.hpp"
#include "grid/grid_layout.hpp"
#include "grid/level_file.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;
using grid::LevelPoint;

/// This rank's share of the file, staged as level points (index: the record number within
/// the share, the share's first record added once the shares before it are counted).
struct Share {
  fs::path file;
  std::uint64_t points = 0, records = 0, dropped = 0;
  Bounds bounds;
  std::optional<std::uint64_t> announced;  // a .pts count line in this share
};

Share stage_share(PointStream& stream, const ReadShare& read, const fs::path& file) {
  Share s;
  s.file = file;
  io::PositionedFile out(file);
  std::vector<LevelPoint> batch;
  stream.scan_share(read, 0, [&](const PointBatch& b) {
    batch.resize(b.positions.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const Vec3& p = b.positions[i];
      batch[i] = {p.x, p.y, p.z, b.input_index[i]};
      s.bounds.extend(p);
    }
    out.write_at(batch.data(), batch.size() * sizeof(LevelPoint), s.points * sizeof(LevelPoint));
    s.points += batch.size();
  });
  out.close();
  s.records = stream.points_in_file();
  s.dropped = stream.dropped_nonfinite();
  s.announced = stream.announced_count();
  return s;
}

/// The whole file's counts and bounds, and this share's first record.
struct Whole {
  std::uint64_t points = 0, records = 0, dropped = 0, first_record = 0;
  Bounds bounds;
};

Whole whole_file(const Share& s, const fs::path& path) {
  Whole w;
  std::array<std::uint64_t, 3> sums{s.points, s.records, s.dropped};
  dist::sum_over_ranks(sums);
  w.points = sums[0], w.records = sums[1], w.dropped = sums[2];
  w.first_record = dist::sum_before(s.records);
  // A .pts count line (one share holds it) against the whole file, as a single read warns.
  const std::uint64_t announced = dist::max_over_ranks(s.announced ? *s.announced + 1 : 0);
  if (dist::ranks().rank == 0 && announced > 0 && announced - 1 != w.records)
    spdlog::warn("{}: the count line announces {} points, the file holds {}", path.string(), announced - 1, w.records);
  std::array<double, 3> lo{s.bounds.min.x, s.bounds.min.y, s.bounds.min.z};
  std::array<double, 3> hi{s.bounds.max.x, s.bounds.max.y, s.bounds.max.z};
  dist::min_over_ranks(lo);
  dist::max_over_ranks(hi);
  w.bounds = w.points == 0 ? Bounds{{0, 0, 0}, {0, 0, 0}} : Bounds{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  return w;
}

/// The rank a cell's census entry goes to (any fixed spread of the codes does).
int census_rank(std::uint64_t code, int ranks) {
  return static_cast<int>(((code + 1) * 0x9E3779B97F4A7C15ULL >> 32) % static_cast<std::uint64_t>(ranks));
}

/// The census of `counts` over every rank: each cell's counts added up at one rank.
grid::CellCensus census_over_ranks(const grid::CellCounts& counts) {
  const int k = dist::ranks().size;
  std::vector<std::string> out(static_cast<std::size_t>(k));
  const std::vector<std::uint64_t>& codes = counts.table.codes();
  for (std::size_t c = 0; c < codes.size(); ++c) {
    const std::array<std::uint64_t, 2> entry{codes[c], counts.count[c]};
    out[static_cast<std::size_t>(census_rank(codes[c], k))].append(reinterpret_cast<const char*>(entry.data()),
                                                                   sizeof entry);
  }
  std::vector<std::array<std::uint64_t, 2>> entries;
  for (const std::string& in : dist::exchange(std::move(out))) dist::append_items(in, entries);
  std::sort(entries.begin(), entries.end());
  std::vector<std::uint64_t> merged;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i == 0 || entries[i][0] != entries[i - 1][0]) merged.push_back(0);
    merged.back() += entries[i][1];
  }
  const grid::CellCensus mine = grid::census_of(merged);
  std::array<std::uint64_t, 4> sums{mine.points, mine.cells, mine.once, mine.twice};
  dist::sum_over_ranks(sums);
  return {sums[0], sums[1], sums[2], sums[3]};
}

/// Sends every staged point to the rank owning its cell; what arrives, in the file's order
/// (senders in rank order, each in its share's order), goes to `file`.
std::uint64_t route_to_owners(const LevelPoint* pts, std::uint64_t count, std::uint64_t first_record,
                              const GridGeometry& geometry, const decimation::RankCuts& cuts, const fs::path& file,
                              std::uint64_t per_round) {
  io::PositionedFile out(file);
  const std::uint64_t received = decimation::route_items<LevelPoint>(
      count, per_round,
      [&](std::uint64_t i) {
        LevelPoint p = pts[i];
        p.index += first_record;
        return p;
      },
      [&](std::uint64_t i, std::vector<int>& to) {
        to.assign(1, cuts.owner(geometry.code(grid::relative({pts[i].x, pts[i].y, pts[i].z}, geometry.origin))));
      },
      out);
  out.close();
  return received;
}

/// Rank 0: every rank's part of the records, in rank order, as `workdir`/points.bin.
void gather_parts(const fs::path& part_file, std::uint64_t bytes, const fs::path& workdir) {
  const std::vector<std::uint64_t> sizes = dist::gather_values_to_root(bytes);
  std::vector<std::uint64_t> at(sizes.size() + 1, 0);
  for (std::size_t r = 0; r < sizes.size(); ++r) at[r + 1] = at[r] + sizes[r];
  const io::MappedFile map = bytes > 0 ? io::MappedFile(part_file) : io::MappedFile();
  std::optional<io::PositionedFile> out;
  if (dist::ranks().rank == 0) out.emplace(workdir / "points.bin");
  dist::pieces_to_root(
      bytes,
      [&](std::uint64_t offset, std::uint64_t size) {
        return std::string(static_cast<const char*>(map.data()) + offset, size);
      },
      [&](int rank, std::uint64_t offset, std::string_view b) {
        out->write_at(b.data(), b.size(), at[static_cast<std::size_t>(rank)] + offset);
      });
  if (out) out->close();
}

}  // namespace

GridOnRanks build_grid_on_ranks(PointStream& stream, const fs::path& workdir, const fs::path& part_dir,
                                const GridParams& params) {
  const auto start = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  const dist::Ranks ranks = dist::ranks();
  const std::string source = stream.path().string();
  std::error_code ec;
  fs::remove_all(part_dir, ec);
  fs::create_directories(part_dir);
  Share share;
  const ReadShare read{static_cast<std::size_t>(ranks.rank), static_cast<std::size_t>(ranks.size)};
  if (!dist::agree_on_errors([&] { share = stage_share(stream, read, part_dir / "share.bin"); })) return {};
  const Whole whole = whole_file(share, stream.path());
  const Vec3 origin = whole.bounds.centre();
  const io::MappedFile staged = share.points > 0 ? io::MappedFile(share.file) : io::MappedFile();
  const DiskGrid::Scan scan = grid::level_scan(staged, whole.first_record);
  const auto fits = [&] {  // one process's message, from rank 0's pass over the whole file
    if (ranks.rank == 0)
      grid::check_float_range([&](const PointStream::Visitor& v) { stream.scan(v); }, whole.bounds, whole.points,
                              origin, source);
  };
  if (!dist::agree_on_errors(fits)) return {};

  GridOnRanks result;
  std::optional<DiskGrid> part;
  {
    const dist::CollectivePhase phase;  // an exception on one rank leaves the others in a collective
    const auto census = [&](const grid::Layout& l, bool sample) {
      return census_over_ranks(sample ? grid::sampled_cells(scan, l, origin)
                                      : grid::count_cells(scan, whole.bounds, origin, l.cell));
    };
    const double cell = grid::choose_cell_size(census, whole.bounds, whole.points, origin, params);
    const GridGeometry geometry = decimation::level_geometry(whole.bounds, cell);
    decimation::CodeHistogram histogram(geometry);
    const auto* pts = static_cast<const LevelPoint*>(staged.data());
    for (std::uint64_t i = 0; i < share.points; ++i)
      histogram.add(geometry.code(grid::relative({pts[i].x, pts[i].y, pts[i].z}, origin)));
    const decimation::RankCuts cuts = histogram.cuts(ranks.size);
    const std::uint64_t budget = resolve_memory_budget(params.memory_budget);
    const std::uint64_t per_round =
        std::max<std::uint64_t>(4096, budget / 16 / sizeof(LevelPoint) / static_cast<std::uint64_t>(ranks.size));
    const fs::path routed_file = part_dir / "routed.bin";
    const std::uint64_t routed =
        route_to_owners(pts, share.points, whole.first_record, geometry, cuts, routed_file, per_round);
    fs::remove(share.file, ec);  // the mapping stays valid
    {
      const io::MappedFile routed_map = routed > 0 ? io::MappedFile(routed_file) : io::MappedFile();
      GridParams same = params;
      same.cell_size = cell;
      part.emplace(DiskGrid::build_within(grid::level_scan(routed_map), whole.bounds, part_dir, same, source));
    }
    fs::remove(routed_file, ec);
    for (const GridRecord& r : part->records())  // routed by the cells the records have (grid::relative)
      if (cuts.owner(part->cell_code(r)) != ranks.rank)
        throw std::logic_error("a point reached rank " + std::to_string(ranks.rank) + " whose cell is another rank's");
    const std::uint64_t owned = part->size();
    const auto gathering = std::chrono::steady_clock::now();
    gather_parts(part->point_file(), owned * sizeof(GridRecord), workdir);
    const double gathered = seconds_since(gathering);
    result.part.emplace(GridPart{std::move(*part), dist::sum_before(owned)});
    const RankFigures mine{owned, seconds_since(start),
                           memory.peak(), dist::bytes_sent() - sent_before};
    result.ranks = dist::gather_values_to_root(mine);
    if (ranks.rank == 0) {
      const auto directory = std::chrono::steady_clock::now();
      result.grid.emplace(DiskGrid::from_sorted_records(geometry, workdir));
      spdlog::info("grid: the ranks' parts gathered in {:.2f} s, the cell directory built in {:.2f} s", gathered,
                   seconds_since(directory));
    }
  }
  result.points_in_file = whole.records;
  result.dropped_nonfinite = whole.dropped;
  return result;
}

}  // namespace crust
