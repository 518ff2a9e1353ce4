#include "crust/replay/replay.hpp"

#include <algorithm>
#include <chrono>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/util/error.hpp"
#include "crust/decimate/merge_graph.hpp"
#include "io/mapped_file.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/rejoin.hpp"
#include "replay/replay_setup.hpp"
#include "replay/vertex_split.hpp"

namespace crust {

namespace {

using replay::CornerMesh;
using replay::kNoCorner;
using replay::kNoNode;
using replay::kNoVertex;
using replay::Region;
using replay::SplitStats;
using replay::VertexSplitter;

struct PendingSplit {
  std::uint32_t v, rank;  // the vertex, and its rank among this iteration's splits (its slots)
};

/// One iteration of the replay, backwards: every vertex whose node was merged in it splits.
class IterationReplay {
 public:
  IterationReplay(CornerMesh& m, const std::vector<Merge>& merges, SplitStats& stats)
      : m_(m), merges_(merges), first_(merges.front().parent), n_(static_cast<std::uint32_t>(m.vertices())),
        t0_(static_cast<std::uint32_t>(m.triangles())), stats_(stats) {}

  /// Runs the splits; returns how many were retried after the first round and how many ran
  /// sequentially at the end.
  std::pair<std::uint64_t, std::uint64_t> run(const ReplayParams& params, const std::vector<std::uint8_t>& cell_levels) {
    if (n_ < params.parallel_min_vertices) {
      const std::uint32_t splits = prepare({0, n_});
      std::vector<PendingSplit> all;
      all.reserve(splits);
      for (std::uint32_t v = 0, k = 0; v < n_; ++v) {
        if (merge_of(v)) all.push_back({v, k++});
      }
      run_sequentially(all);
      return {0, 0};
    }
    const std::vector<std::vector<std::uint32_t>> levels = replay::morton_cells(cell_levels, params.cell_vertices, 3);
    prepare(levels[0]);
    std::vector<PendingSplit> pending = first_round(levels[0]);
    const std::uint64_t retried = pending.size();
    for (std::size_t l = 1; l < levels.size() && !pending.empty(); ++l) pending = retry(levels[l], pending);
    run_sequentially(pending);
    return {retried, pending.size()};
  }

 private:
  const Merge* merge_of(std::uint32_t v) const {
    const std::uint64_t k = std::uint64_t{m_.node[v].value} - first_;  // wraps for earlier nodes
    return k < merges_.size() ? &merges_[k] : nullptr;
  }
  bool split(VertexSplitter& s, const PendingSplit& p, const Region* region) {
    const Merge& mg = *merge_of(p.v);
    return s.split(p.v, replay::compact(NodeId{mg.a}), replay::compact(NodeId{mg.b}), n_ + p.rank, t0_ + 2 * p.rank,
                   region);
  }
  /// Counts the splits per cell (rank_ at every cell start) and makes room for them: one new
  /// vertex and two triangle slots per split, holes until used.
  std::uint32_t prepare(const std::vector<std::uint32_t>& starts) {
    cells_ = starts;
    rank_.assign(starts.size(), 0);
    tbb::parallel_for(std::size_t{0}, starts.size() - 1, [&](std::size_t i) {
      std::uint32_t count = 0;
      for (std::uint32_t v = starts[i]; v < starts[i + 1]; ++v) count += merge_of(v) ? 1 : 0;
      rank_[i + 1] = count;
    });
    for (std::size_t i = 1; i < rank_.size(); ++i) rank_[i] += rank_[i - 1];
    const std::uint32_t splits = rank_.back();
    m_.node.resize(n_ + splits, kNoNode);
    m_.vertex_corner.resize(n_ + splits, kNoCorner);
    m_.vertex.resize(3 * (std::size_t{t0_} + 2 * splits), kNoVertex);
    m_.opposite.resize(m_.vertex.size(), kNoCorner);
    return splits;
  }
  Region region(std::uint32_t lo, std::uint32_t hi) const {
    const auto rank_at = [&](std::uint32_t v) {
      return rank_[static_cast<std::size_t>(std::lower_bound(cells_.begin(), cells_.end(), v) - cells_.begin())];
    };
    return {lo, hi, n_ + rank_at(lo), n_ + rank_at(hi)};
  }
  /// Every cell's splits in parallel, each confined to its cell.
  std::vector<PendingSplit> first_round(const std::vector<std::uint32_t>& starts) {
    return in_cells(starts, [&](const Region& cell, VertexSplitter& s, std::vector<PendingSplit>& deferred) {
      for (std::uint32_t v = cell.lo, k = cell.new_lo - n_; v < cell.hi; ++v) {
        if (!merge_of(v)) continue;
        if (!split(s, {v, k}, &cell)) deferred.push_back({v, k});
        ++k;
      }
    });
  }
  /// The splits that reached outside their cell, again in parallel in bigger cells.
  std::vector<PendingSplit> retry(const std::vector<std::uint32_t>& starts, const std::vector<PendingSplit>& pending) {
    return in_cells(starts, [&](const Region& cell, VertexSplitter& s, std::vector<PendingSplit>& deferred) {
      const auto by_vertex = [](const PendingSplit& p, std::uint32_t v) { return p.v < v; };
      const auto begin = std::lower_bound(pending.begin(), pending.end(), cell.lo, by_vertex);
      const auto end = std::lower_bound(begin, pending.end(), cell.hi, by_vertex);
      for (auto p = begin; p != end; ++p) {
        if (!split(s, *p, &cell)) deferred.push_back(*p);
      }
    });
  }
  /// Runs `cell_splits(region, splitter, deferred)` for every cell in parallel; returns the
  /// deferred splits in cell order and adds up the statistics.
  template <class CellSplits>
  std::vector<PendingSplit> in_cells(const std::vector<std::uint32_t>& starts, const CellSplits& cell_splits) {
    const std::size_t cells = starts.size() - 1;
    std::vector<std::vector<PendingSplit>> deferred(cells);
    std::vector<SplitStats> stats(cells);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1), [&](const auto& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        VertexSplitter s(m_);
        cell_splits(region(starts[i], starts[i + 1]), s, deferred[i]);
        stats[i] = s.stats();
      }
    });
    std::vector<PendingSplit> out;
    for (std::size_t i = 0; i < cells; ++i) {
      out.insert(out.end(), deferred[i].begin(), deferred[i].end());
      stats_ += stats[i];
    }
    return out;
  }
  void run_sequentially(const std::vector<PendingSplit>& pending) {
    VertexSplitter s(m_);
    for (const PendingSplit& p : pending) split(s, p, nullptr);
    stats_ += s.stats();
  }

  CornerMesh& m_;
  const std::vector<Merge>& merges_;
  const std::uint64_t first_;  // an iteration's parents are consecutive from here
  const std::uint32_t n_, t0_;   // vertices and triangles before the iteration
  SplitStats& stats_;
  std::vector<std::uint32_t> cells_, rank_;  // finest cell starts; splits before each
};

/// The mesh without the holes, in absolute positions (`grid`'s origin), freeing the corner
/// table as it is copied out; vertices that are leaves (node < leaves) get their input index.
Mesh mesh_without_holes(CornerMesh& m, const DiskGrid& grid, std::uint64_t leaves) {
  m.opposite = {};
  m.vertex_corner = {};
  std::vector<std::uint32_t> new_vertex(m.vertices(), kNoVertex);
  std::uint32_t live = 0;
  for (std::uint32_t v = 0; v < m.vertices(); ++v) {
    if (m.node[v] != kNoNode) new_vertex[v] = live++;
  }
  Mesh out;
  out.origin = grid.origin();
  out.vertices.resize(live);
  out.vertex_input_index.resize(live);
  tbb::parallel_for(std::uint32_t{0}, static_cast<std::uint32_t>(m.vertices()), [&](std::uint32_t v) {
    if (new_vertex[v] == kNoVertex) return;
    out.vertices[new_vertex[v]] = m.pos(v);
    const std::uint64_t node = m.node[v].value;
    out.vertex_input_index[new_vertex[v]] = node < leaves ? grid.record(node).index : kNoInputIndex;
  });
  m.node = {};
  out.triangles.reserve(m.triangles());
  for (std::size_t t = 0; t < m.triangles(); ++t) {
    if (m.hole(static_cast<std::uint32_t>(t))) continue;
    out.triangles.push_back({new_vertex[m.vertex[3 * t]], new_vertex[m.vertex[3 * t + 1]], new_vertex[m.vertex[3 * t + 2]]});
  }
  m.vertex = {};
  return out;
}

}  // namespace

Mesh replay_merges(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                   const ReplayParams& params, ReplayStats* stats_out, const std::vector<std::uint64_t>* left_out) {
  const MergeGraphReader graph(decimation.merges);
  const io::MappedFile node_map(decimation.nodes);
  const std::uint64_t node_count = node_map.size() / sizeof(GraphNode);
  if (node_count >= kNoNode.value) throw resource_error(decimation.nodes.string() + ": too many merge graph nodes for the replay");
  const std::uint64_t leaves = decimation.leaves;
  if (leaves >= kNoCorner / 6) throw resource_error(decimation.nodes.string() + ": too many points for the replay's 32-bit corner table");

  replay::ReducedTable table = replay::reduced_table(reduced, decimation, node_map, left_out);
  CornerMesh& m = table.m;
  SplitStats& stats = table.stats;
  const replay::RejoinResult& rejoined = table.rejoined;
  std::uint64_t retried = 0, sequential = 0;
  std::size_t peak_bytes = 0;
  const auto table_bytes = [&] {
    return m.node.capacity() * sizeof(replay::CompactNodeId) + m.vertex_corner.capacity() * 4 + m.vertex.capacity() * 4 + m.opposite.capacity() * 4;
  };
  for (std::size_t it = graph.iterations(); it-- > 0;) {
    const std::vector<Merge> merges = graph.read(it);
    if (merges.empty()) continue;
    // Neighbours close in memory again (and the previous iteration's unused slots dropped);
    // reserved for the final sizes, so that the arrays never reallocate.
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<std::uint8_t> cell_levels = replay::reorder_spatially(m, leaves, 2 * leaves + 64);
    const auto t1 = std::chrono::steady_clock::now();
    const auto [r, s] = IterationReplay(m, merges, stats).run(params, cell_levels);
    retried += r;
    sequential += s;
    peak_bytes = std::max(peak_bytes, table_bytes());
    const auto t2 = std::chrono::steady_clock::now();
    spdlog::debug("replay of iteration {}: {} vertices, renumbering {:.2f} s, splits {:.2f} s ({} retried, {} sequential)",
                  it + 1, m.vertices(), std::chrono::duration<double>(t1 - t0).count(),
                  std::chrono::duration<double>(t2 - t1).count(), r, s);
  }
  VertexSplitter finish(m);  // the last iteration's unused slots are holes still
  finish.unfold_all();
  stats += finish.stats();
  const std::uint64_t folds = replay::count_fold_overs(m);
  Mesh out = mesh_without_holes(m, grid, leaves);
  if (stats_out) {
    *stats_out = {out.vertices.size(), out.triangles.size(), stats.splits, retried, sequential, stats.flips,
                  stats.blocked_flips, stats.unfold_flips, stats.boundary_growths, stats.walk_blocked,
                  stats.swapped_children, stats.sector_misses, folds,
                  leaves - std::min<std::uint64_t>(leaves, out.vertices.size()), rejoined.joined, rejoined.not_placed,
                  replay::leaves_under(left_out, decimation, node_map),
                  static_cast<double>(peak_bytes) / static_cast<double>(std::max<std::size_t>(1, out.vertices.size()))};
  }
  return out;
}

}  // namespace crust
