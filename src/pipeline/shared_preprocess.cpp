// A denoising iteration over the ranks of a shared job (run_stages.hpp): rank 0's grid is
// spread as a decimation's first level is (contiguous Morton ranges of its cells with a
// halo of one cell, decimate/rank_levels.hpp); every rank moves its own points whose k + 1
// nearest records its halo proves (nearer than 0.75 cells: every record that near is in the
// rank's part, so the step reads exactly what it reads in one process), and rank 0 gets the
// results rank by rank, in record order: it moves the unproven points itself on its whole
// grid and writes the next grid as transform_grid does, so that it is the single process's.
#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <tbb/parallel_for.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "decimate/rank_levels.hpp"
#include "grid/level_file.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;

/// A moved point as its rank sends it: kept at (x, y, z), dropped, or left to rank 0.
struct Moved {
  double x, y, z;
  std::uint64_t what;  // kKept, kDropped, kUnproven
};
constexpr std::uint64_t kKept = 0, kDropped = 1, kUnproven = 2;

/// A rank's figures of one pass.
struct Figures {
  double seconds;
  std::uint64_t peak, sent;  // peak private bytes over the pass, bytes sent in it
};

struct Start {
  std::uint64_t size = 0;
  GridGeometry geometry;
};

Start broadcast_start(const DiskGrid* grid) {
  Start s;
  if (grid) s = {grid->size(), grid->geometry()};
  dist::broadcast_value(s);
  return s;
}

/// This rank's points moved, in record order.
std::vector<Moved> move_owned(const decimation::RankLevel& l, const GridPass& pass, std::uint64_t level_size) {
  const DiskGrid& g = *l.grid;
  const double reach = (l.width - 0.25) * l.geometry.cell;
  const std::size_t wanted = std::min<std::uint64_t>(pass.k + 1, level_size);
  std::vector<Moved> out(l.owned());
  tbb::parallel_for(l.own_first, l.own_last, [&](std::size_t r) {
    Moved& m = out[r - l.own_first];
    const Vec3 p = g.position(g.record(r));
    const std::vector<std::size_t> nn = g.knn(p, wanted);
    if (nn.size() < wanted || !(norm(g.position(g.record(nn.back())) - p) < reach)) {
      m.what = kUnproven;
      return;
    }
    const std::optional<Vec3> q = pass.step(g, r);
    m = q ? Moved{q->x, q->y, q->z, kKept} : Moved{0, 0, 0, kDropped};
  });
  return out;
}

/// Rank 0: every rank's results in record order into `file` as the next grid's points;
/// the unproven ones moved here on the whole grid. Returns how many were.
std::uint64_t write_moved(const DiskGrid& from, const GridPass& pass, const std::vector<Moved>& mine,
                          const fs::path& file, std::uint64_t& changed) {
  io::PositionedFile out(file);
  std::uint64_t next = 0, written = 0, unproven = 0;
  std::vector<Moved> theirs;
  dist::stream_to_root({}, [&](int rank, std::string_view bytes) {
    const std::vector<Moved>* part = &mine;
    if (rank != 0) {
      theirs.resize(bytes.size() / sizeof(Moved));
      if (!theirs.empty()) std::memcpy(theirs.data(), bytes.data(), theirs.size() * sizeof(Moved));
      part = &theirs;
    }
    const std::size_t first = next;
    std::vector<grid::LevelPoint> kept(part->size());
    std::vector<std::uint8_t> keep(part->size(), 0);
    std::atomic<std::uint64_t> moved_here{0}, left{0};
    tbb::parallel_for(std::size_t{0}, part->size(), [&](std::size_t i) {
      const std::size_t r = first + i;
      const GridRecord& rec = from.record(r);
      std::optional<Vec3> q;
      const Moved& m = (*part)[i];
      if (m.what == kUnproven) {
        q = pass.step(from, r);
        left.fetch_add(1, std::memory_order_relaxed);
      } else if (m.what == kKept) {
        q = Vec3{m.x, m.y, m.z};
      }
      if (!q) return;
      keep[i] = 1;
      kept[i] = {q->x, q->y, q->z, rec.index};
      if (*q != from.position(rec)) moved_here.fetch_add(1, std::memory_order_relaxed);
    });
    std::size_t n = 0;
    for (std::size_t i = 0; i < kept.size(); ++i)
      if (keep[i]) kept[n++] = kept[i];
    out.write_at(kept.data(), n * sizeof(grid::LevelPoint), written * sizeof(grid::LevelPoint));
    written += n;
    next += part->size();
    changed += moved_here.load();
    unproven += left.load();
  });
  out.close();
  if (next != from.size()) throw std::logic_error("a denoising over the ranks lost points");
  return unproven;
}

}  // namespace

std::optional<DiskGrid> pass_on_ranks(const DiskGrid* from, const fs::path& dir, const fs::path& rank_dir,
                                      const GridParams& grid_params, const GridPass& pass, std::uint64_t* moved,
                                      RankPass* figures, const GridPart* part) {
  const dist::CollectivePhase phase;  // an exception on one rank leaves the others in a collective
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  const Start start = broadcast_start(from);
  decimation::LevelSource source;
  source.grid = from;
  source.part = part;
  source.geometry = start.geometry;
  const std::uint64_t per_round = std::max<std::uint64_t>(
      4096, resolve_memory_budget(grid_params.memory_budget) / 16 / sizeof(decimation::RankPoint) /
                static_cast<std::uint64_t>(dist::ranks().size));
  std::vector<Moved> mine;
  {
    const decimation::RankLevel level = decimation::distribute_level(source, 1, rank_dir, per_round);
    mine = move_owned(level, pass, start.size);
  }
  std::error_code ec;
  fs::remove_all(rank_dir, ec);
  Figures mine_figures{std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0, 0};
  if (!from) {
    std::string bytes = dist::bytes_of(mine);
    mine = {};
    dist::stream_to_root(bytes, [](int, std::string_view) {});
    mine_figures.peak = memory.peak(), mine_figures.sent = dist::bytes_sent() - sent_before;
    dist::gather_values_to_root(mine_figures);
    return std::nullopt;
  }
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw resource_error(dir.string() + ": cannot create a preprocessing directory (" + ec.message() + ")");
  const fs::path level_file = dir / "level.tmp";
  std::uint64_t changed = 0;
  const std::uint64_t unproven = write_moved(*from, pass, mine, level_file, changed);
  mine = {};
  mine_figures.peak = memory.peak(), mine_figures.sent = dist::bytes_sent() - sent_before;
  const std::vector<Figures> parts = dist::gather_values_to_root(mine_figures);
  if (moved) *moved += changed;
  if (figures) {
    figures->seconds.resize(parts.size(), 0.0);
    figures->peak_private_bytes.resize(parts.size(), 0);
    figures->bytes_sent.resize(parts.size(), 0);
    for (std::size_t r = 0; r < parts.size(); ++r) {
      const Figures& f = parts[r];
      figures->seconds[r] += f.seconds;
      figures->peak_private_bytes[r] = std::max(figures->peak_private_bytes[r], f.peak);
      figures->bytes_sent[r] += f.sent;
    }
    figures->unproven += unproven;
  }
  GridParams same = grid_params;
  same.cell_size = from->cell_size();  // as transform_grid: the same cells
  DiskGrid next = [&] {
    const io::MappedFile points(level_file);
    return DiskGrid::build(grid::level_scan(points), dir, same);
  }();
  fs::remove(level_file, ec);
  return next;
}

}  // namespace crust
