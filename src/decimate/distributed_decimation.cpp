// The decimation over the ranks of an MPI job: every level's cells are cut into contiguous
// Morton ranges, one per rank, balanced by point count (rank_partition.hpp); each rank finds
// the nearest neighbour of its own points in its records and a halo of the cells around
// them, widened until every answer is provably the whole grid's; a pair is merged by the
// owner of its lower record, which needs the partner's own nearest neighbour from the
// partner's owner. Records keep the whole grid's order on every rank, and the points of a
// level come out in record order (level_steps.hpp), so the forest, its node numbers, the
// next levels and the reduced points are those of decimate() bit for bit. Rank 0 holds the
// input grid, writes the merge graph and gets the reduced points.
#include "crust/decimate/decimation.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "decimate/level_steps.hpp"
#include "decimate/rank_levels.hpp"
#include "decimate/rank_nearest.hpp"
#include "grid/grid_layout.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;
using namespace decimation;

/// Far records are asked of every rank up to this many, or one per kPointsPerFarQuery
/// points of the level; beyond, the level is sent again with a wider halo.
constexpr std::uint64_t kFarQueries = 4096;
constexpr std::uint64_t kPointsPerFarQuery = 256;

/// One iteration's output on this rank: the merges and parents (numbered), the points
/// written to the next level file, and their bounds.
struct RankIteration {
  std::vector<Merge> merges;
  std::vector<GraphNode> parents;
  std::uint64_t written = 0;
  Bounds bounds;
};

/// Emits the owned records in order: carried, a pair's parent at its lower record, nothing
/// at its upper one. Parents are numbered from next_id after the lower ranks' parents.
RankIteration emit_level(const RankLevel& l, const Nearest& n, const Vec3& origin0, std::uint64_t next_id,
                         const fs::path& level_file) {
  const std::unordered_map<std::uint64_t, std::uint64_t> halo = halo_nearest(l, n);
  const DiskGrid& g = *l.grid;
  enum Role : std::uint8_t { carried, parent, partner };
  std::vector<std::uint8_t> role(l.owned(), carried);
  std::uint64_t pairs = 0;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) {
    const Partner s = partner_of(l, n, r);
    if (s.node == kNoNode) continue;
    std::uint64_t back = kNoNode;  // the node nearest to s
    if (s.owned) {
      back = n.nearest_node(l, s.record);
    } else if (const auto far = n.far_answers.find(s.node); far != n.far_answers.end()) {
      back = far->second.node;
    } else if (const auto it = halo.find(s.node); it != halo.end()) {
      back = it->second;
    }
    // Else s is a far record's partner beyond the halo that is not far itself: its nearest
    // neighbour is nearer than the halo reaches, so nearer than r (at least that far): not mutual.
    if (back != l.node[r]) continue;
    role[r - l.own_first] = s.first ? partner : parent;
    pairs += s.first ? 0 : 1;
  }
  RankIteration out;
  std::uint64_t id = next_id + dist::sum_before(pairs);
  io::PositionedFile file(level_file);
  std::vector<RankPoint> chunk;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) {
    const Role what = static_cast<Role>(role[r - l.own_first]);
    if (what == partner) continue;
    const Vec3 p = g.position(g.record(r));
    if (what == carried) {
      chunk.push_back({p.x, p.y, p.z, l.node[r], l.weight[r], 0});
    } else {
      const Partner s = partner_of(l, n, r);
      const PairMerge m = merge_pair(p, l.weight[r], s.position, s.weight, origin0);
      out.merges.push_back({id, l.node[r], s.node});
      out.parents.push_back(m.node);
      chunk.push_back({m.position.x, m.position.y, m.position.z, id++, m.node.weight, 0});
    }
    out.bounds.extend({chunk.back().x, chunk.back().y, chunk.back().z});
    if (chunk.size() == PointStream::kBatchSize || r + 1 == l.own_last) {
      file.write_at(chunk.data(), chunk.size() * sizeof(RankPoint), out.written * sizeof(RankPoint));
      out.written += chunk.size();
      chunk.clear();
    }
  }
  if (!chunk.empty()) {
    file.write_at(chunk.data(), chunk.size() * sizeof(RankPoint), out.written * sizeof(RankPoint));
    out.written += chunk.size();
  }
  file.close();
  return out;
}

/// Rank 0 appends every rank's merges and parents to the graph, in rank order (= id order).
void graph_to_root(const RankIteration& it, MergeGraphWriter* graph, const io::PositionedFile* nodes) {
  std::string mine(sizeof(std::uint64_t), '\0');
  const std::uint64_t count = it.merges.size();
  std::memcpy(mine.data(), &count, sizeof count);
  mine.append(reinterpret_cast<const char*>(it.merges.data()), count * sizeof(Merge));
  mine.append(reinterpret_cast<const char*>(it.parents.data()), count * sizeof(GraphNode));
  dist::stream_to_root(mine, [&](int, std::string_view bytes) {
    std::uint64_t n = 0;
    std::memcpy(&n, bytes.data(), sizeof n);
    if (n == 0) return;
    std::vector<Merge> merges(n);
    std::memcpy(merges.data(), bytes.data() + sizeof n, n * sizeof(Merge));
    graph->append(merges);
    nodes->write_at(bytes.data() + sizeof n + n * sizeof(Merge), n * sizeof(GraphNode),
                    merges.front().parent * sizeof(GraphNode));
  });
}

/// The reduced points on rank 0: every rank's owned records of the last level, in order.
void reduced_to_root(const RankLevel& l, DecimationResult& result) {
  struct Reduced {
    double x, y, z;
    std::uint64_t node;
  };
  std::string mine;
  for (std::size_t r = l.own_first; r < l.own_last; ++r) {
    const Vec3 p = l.grid->position(l.grid->record(r));
    const Reduced e{p.x, p.y, p.z, l.node[r]};
    mine.append(reinterpret_cast<const char*>(&e), sizeof e);
  }
  dist::stream_to_root(mine, [&](int, std::string_view bytes) {
    for (std::size_t at = 0; at + sizeof(Reduced) <= bytes.size(); at += sizeof(Reduced)) {
      Reduced e;
      std::memcpy(&e, bytes.data() + at, sizeof e);
      result.reduced.input_index.push_back(result.reduced.positions.size());
      result.reduced.positions.push_back({e.x, e.y, e.z});
      result.reduced_nodes.push_back(NodeId{e.node});
    }
  });
}

}  // namespace

namespace {

/// What rank 0 tells the others before the first level.
struct Start {
  std::uint64_t leaves = 0, target = 0;
  Vec3 origin0;
  GridGeometry geometry;
};

Start broadcast_start(const DiskGrid* grid, std::uint64_t target) {
  Start s;
  if (grid) s = {grid->size(), target, grid->origin(), grid->geometry()};
  dist::broadcast_value(s);
  return s;
}

/// The next level's source from this iteration's output (every rank's level file).
LevelSource next_source(const RankIteration& it, const fs::path& file, double spacing, const GridParams& grid_params) {
  LevelSource s;
  s.first = false;
  s.file = file;
  s.count = it.written;
  s.bounds = it.bounds;
  dist::min_over_ranks(std::span<double>(&s.bounds.min.x, 3));
  dist::max_over_ranks(std::span<double>(&s.bounds.max.x, 3));
  s.params = grid_params;
  s.params.cell_size = kLevelCellSpacings * spacing;
  s.geometry = level_geometry(s.bounds, s.params.cell_size);
  return s;
}

/// The sum of the ranks' fixed-point distance sums (all_gather: the 128-bit sums exactly).
NeighbourDistanceSum sum_over_ranks(const NeighbourDistanceSum& mine) {
  NeighbourDistanceSum total;
  for (const std::string& part : dist::all_gather(std::string(reinterpret_cast<const char*>(&mine.units), sizeof mine.units))) {
    NeighbourDistanceSum s;
    std::memcpy(&s.units, part.data(), sizeof s.units);
    total.merge(s);
  }
  return total;
}

/// This rank's part of the level, its halo widened until every owned point's nearest
/// neighbour is exact (`final`: the last level, no queries, no halo).
RankLevel exact_level(const LevelSource& source, std::uint64_t level_size, bool final, const fs::path& dir,
                      std::uint64_t per_round, Nearest& nearest) {
  for (int width = final ? 0 : 1;;) {
    RankLevel level = distribute_level(source, width, dir, per_round);
    if (final) return level;
    nearest = nearest_of_owned(level, level_size);
    const auto far = static_cast<std::uint64_t>(dist::sum_over_ranks(static_cast<std::int64_t>(nearest.far_count)));
    if (far == 0) return level;
    if (far <= std::max<std::uint64_t>(kFarQueries, level_size / kPointsPerFarQuery)) {
      const auto t0 = std::chrono::steady_clock::now();
      answer_far(level, nearest);
      spdlog::info("decimation: {} nearest neighbours lie beyond the ranks' halo of {} cells: asked of every rank "
                   "({:.2f} s)", far, width, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      return level;
    }
    const int needed = static_cast<int>(dist::max_over_ranks(static_cast<std::uint64_t>(nearest.needed_width)));
    spdlog::info("decimation: {} nearest neighbours lie beyond the ranks' halo of {} cells: sending the level again "
                 "with {}", far, width, needed);
    width = needed;
  }
}

}  // namespace

DecimationResult decimate_on_ranks(const DiskGrid* grid, const fs::path& workdir, std::uint64_t target,
                                   const DecimateParams& params, const GridParams& grid_params,
                                   const GridPart* part) {
  const dist::CollectivePhase phase;  // an exception on one rank leaves the others in a collective
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  RankFigures figures;
  const Start start = broadcast_start(grid, target);
  const bool root = dist::ranks().rank == 0;
  DecimationResult result;
  result.leaves = start.leaves;
  result.merges = workdir / "merges.bin";
  result.nodes = workdir / "nodes.bin";
  std::optional<io::PositionedFile> nodes;
  std::optional<MergeGraphWriter> graph;
  if (root) {
    nodes.emplace(result.nodes);
    write_leaves(*grid, *nodes);
    graph.emplace(result.merges, start.leaves);
  }
  const std::uint64_t budget = resolve_memory_budget(grid_params.memory_budget);
  const std::uint64_t per_round = std::max<std::uint64_t>(
      4096, budget / 16 / sizeof(RankPoint) / static_cast<std::uint64_t>(dist::ranks().size));
  LevelSource source;
  source.grid = grid;
  source.part = part;
  source.geometry = start.geometry;
  std::uint64_t level_size = start.leaves, next_id = start.leaves;
  bool stopped = false;
  int file_flip = 0;
  const fs::path level_dir = workdir / "rank-level";
  std::error_code ec;
  for (;;) {
    const bool final = stopped || level_size <= start.target || static_cast<int>(result.iterations) >= params.max_iterations;
    Nearest nearest;
    const RankLevel level = exact_level(source, level_size, final, level_dir, per_round, nearest);
    if (source.first) {
      figures.points = level.owned();
      // Test hook (tests/dist/test_mpi_decimation.cpp): hold every rank inside the decimation.
      if (const char* pause = std::getenv("CRUST_DEBUG_PAUSE_IN_DECIMATION_MS"))
        std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(pause)));
    }
    if (!source.first) fs::remove(source.file, ec);  // sent: the level file goes
    if (final) {
      reduced_to_root(level, result);
      break;
    }
    const fs::path file = workdir / ("rank-level-" + std::to_string(file_flip ^= 1) + ".tmp");
    if (graph) graph->begin_iteration(static_cast<std::uint32_t>(result.iterations));
    const RankIteration it = emit_level(level, nearest, start.origin0, next_id, file);
    graph_to_root(it, graph ? &*graph : nullptr, nodes ? &*nodes : nullptr);
    if (graph) graph->end_iteration();
    std::uint64_t counts[2] = {it.written, it.merges.size()};
    dist::sum_over_ranks(counts);
    const double spacing = next_level_spacing(sum_over_ranks(nearest.sum), level.geometry.cell, level_size, counts[0]);
    ++result.iterations;
    spdlog::info("decimation iteration {} on {} ranks: {} -> {} points ({} mutually nearest pairs merged; this rank "
                 "owned {})", result.iterations, dist::ranks().size, level_size, counts[0], counts[1], level.owned());
    next_id += counts[1];
    level_size = counts[0];
    stopped = counts[1] == 0;
    source = next_source(it, file, spacing, grid_params);
  }
  fs::remove_all(level_dir, ec);
  if (graph) graph->close();
  if (nodes) nodes->close();
  result.stats = {start.leaves, level_size, start.target, result.iterations, next_id - start.leaves};
  figures.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  figures.peak_private_bytes = memory.peak();
  figures.bytes_sent = dist::bytes_sent() - sent_before;
  result.ranks = dist::gather_values_to_root(figures);
  return result;
}

}  // namespace crust
