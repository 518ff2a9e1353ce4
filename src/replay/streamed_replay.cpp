// The streamed replay (see streamed_replay.hpp).
#include "crust/replay/streamed_replay.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "crust/decimate/merge_graph.hpp"
#include "crust/util/error.hpp"
#include "io/mapped_file.hpp"
#include "crust/util/morton.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/replay_setup.hpp"
#include "replay/split_geometry.hpp"
#include "replay/streamed_state.hpp"
#include "replay/vertex_split.hpp"

namespace crust {

namespace {

/// Rings of triangles kept in memory around the vertices of unfinished regions: the splits
/// there and the unfolding after them reach about that far.
constexpr std::uint8_t kKeptRings = 3;

using replay::CompactNodeId;
using replay::CornerMesh;
using replay::kNoCorner;
using replay::kNoNode;
using replay::kNoVertex;

/// The reduced mesh (m0, every vertex in Morton order and given a region) and the part of the
/// full-resolution mesh in memory (w), with the maps between them.
class StreamedReplay {
 public:
  StreamedReplay(CornerMesh& m0, const MergeGraphReader& graph, const std::filesystem::path& merges_path,
                 std::uint64_t leaves, const DiskGrid& grid, StagedMeshWriter& out, const StreamedReplayParams& params,
                 replay::StreamedState state)
      : m0_(m0), graph_(graph), merges_path_(merges_path), leaves_(leaves), grid_(grid), out_(out), params_(params),
        s_(std::move(state)) {
    s_.w.nodes = m0.nodes;
    walls_.frontier = &s_.frontier;
    walls_.walls = true;
    splitter_.restore_stats(s_.splitter_stats);
  }

  /// The regions after s_.regions_done (none done: a fresh state), a checkpoint after each.
  void run(const StreamedReplayCheckpoints& checkpoints) {
    for (std::uint32_t u = 0; u < m0_.vertices(); ++u)
      if (m0_.node[u] != kNoNode) bounds_.extend(m0_.pos(u));
    if (bounds_.empty()) bounds_.extend({0, 0, 0});
    assign_regions();
    if (s_.regions_done == 0) {
      s_.w_of_v0.assign(m0_.vertices(), kNoVertex);
      s_.w_of_t0.assign(m0_.triangles(), kNoVertex);
      s_.loaded.assign(m0_.triangles(), 0);
    } else if (s_.regions_done > regions()) {
      throw input_error(checkpoints.resume_from.string(), "a replay checkpoint after region " +
                                                              std::to_string(s_.regions_done) + " of " +
                                                              std::to_string(regions()));
    }
    for (std::uint32_t r = s_.regions_done; r < region_start_.size() - 1; ++r) {
      load(r);
      split_region(r);
      splitter_.unfold_all(&walls_);
      s_.peak_vertices = std::max<std::uint64_t>(s_.peak_vertices, s_.w.vertices());
      s_.peak_triangles = std::max<std::uint64_t>(s_.peak_triangles, s_.w.triangles());
      s_.peak_bytes = std::max(s_.peak_bytes, bytes_in_memory());
      stream_out(r);
      compact();
      if (checkpoints.region_done) checkpoint(r + 1, checkpoints);
    }
  }

  replay::SplitStats split_stats() const {
    replay::SplitStats all = s_.cell_stats;
    all += splitter_.stats();
    return all;
  }
  std::uint64_t regions() const { return region_start_.size() - 1; }
  const replay::StreamedState& state() const { return s_; }

 private:
  void assign_regions() { region_start_ = replay::region_starts(m0_, params_.region_points, region_of_); }

  /// Loads every reduced triangle within margin_rings rings of region r's vertices.
  void load(std::uint32_t r) {
    std::vector<std::uint32_t> ring;
    for (std::uint32_t u = region_start_[r]; u < region_start_[r + 1]; ++u) ring.push_back(u);
    std::vector<std::uint32_t> reached = ring;
    std::vector<std::uint8_t>& seen = seen_;
    seen.assign(m0_.vertices(), 0);
    for (const std::uint32_t u : ring) seen[u] = 1;
    for (int k = 0; k <= params_.margin_rings; ++k) {
      std::vector<std::uint32_t> next;
      for (const std::uint32_t u : ring) {
        m0_.for_each_triangle_at(u, [&](std::uint32_t t0) {
          if (!s_.loaded[t0]) load_triangle(t0);
          if (k == params_.margin_rings) return;
          for (std::uint32_t c = 3 * t0; c < 3 * t0 + 3; ++c) {
            const std::uint32_t x = m0_.vertex[c];
            if (!seen[x]) seen[x] = 1, next.push_back(x);
          }
        });
      }
      ring = std::move(next);
    }
  }

  std::uint32_t vertex_for(std::uint32_t u) {
    if (s_.w_of_v0[u] != kNoVertex) return s_.w_of_v0[u];
    const auto v = static_cast<std::uint32_t>(s_.w.vertices());
    add_vertex(m0_.node[u], region_of_[u]);
    s_.w_of_v0[u] = v;
    return v;
  }
  void add_vertex(CompactNodeId node, std::uint32_t region) {
    s_.w.node.push_back(node);
    s_.w.vertex_corner.push_back(kNoCorner);
    s_.owner.push_back(region);
    s_.frontier.push_back(0);
    s_.out_id.push_back(kNoVertex);
  }

  /// Reduced triangle t0 into memory, linked to its loaded neighbours; edges to those not
  /// loaded yet are frontier edges (kNoCorner, counted at both ends).
  void load_triangle(std::uint32_t t0) {
    s_.loaded[t0] = 1;
    const auto t = static_cast<std::uint32_t>(s_.w.triangles());
    s_.w_of_t0[t0] = t;
    for (std::uint32_t k = 0; k < 3; ++k) s_.w.vertex.push_back(vertex_for(m0_.vertex[3 * t0 + k]));
    for (std::uint32_t k = 0; k < 3; ++k) s_.w.opposite.push_back(kNoCorner);
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t c = 3 * t + k;
      if (s_.w.vertex_corner[s_.w.vertex[c]] == kNoCorner) s_.w.vertex_corner[s_.w.vertex[c]] = c;
      const std::uint32_t o0 = m0_.opposite[3 * t0 + k];
      if (o0 == kNoCorner) continue;  // a boundary of the reduced mesh
      const std::uint32_t a = s_.w.vertex[CornerMesh::next(c)], b = s_.w.vertex[CornerMesh::prev(c)];
      if (s_.loaded[o0 / 3]) {
        // Its neighbour is untouched since it was loaded: a triangle with a frontier edge has
        // vertices without their whole star, which no split enters.
        const std::uint32_t o = 3 * s_.w_of_t0[o0 / 3] + o0 % 3;
        s_.w.opposite[c] = o;
        s_.w.opposite[o] = c;
        --s_.frontier[a], --s_.frontier[b];
      } else {
        ++s_.frontier[a], ++s_.frontier[b];
      }
    }
  }

  /// Splits region r's vertices down to their leaves, iterations backwards. An iteration's
  /// splits run in parallel in Morton cells (intervals of the Morton codes of their vertices,
  /// about params.cell_splits splits each), each confined to the triangles whose vertices are in its
  /// cell and have their whole star in memory; those that reach outside run afterwards one
  /// after another, with walls only where memory ends. The cells depend on the positions
  /// only, so the result does not depend on the threads.
  void split_region(std::uint32_t r) {
    std::vector<std::vector<std::uint32_t>> pending(graph_.iterations());  // vertices per iteration of their node
    const auto add = [&](std::uint32_t v) {
      if (s_.w.node[v] == kNoNode || s_.w.node[v].value < leaves_) return;
      const std::optional<std::size_t> it = graph_.iteration_of(s_.w.node[v].value);
      if (!it) throw input_error(merges_path_.string(), "node " + std::to_string(s_.w.node[v].value) + " has no merge");
      pending[*it].push_back(v);
    };
    for (std::uint32_t u = region_start_[r]; u < region_start_[r + 1]; ++u)
      if (s_.w_of_v0[u] != kNoVertex) add(s_.w_of_v0[u]);
    for (std::size_t it = pending.size(); it-- > 0;) {
      std::vector<std::uint32_t> splits = std::move(pending[it]);
      if (splits.empty()) continue;
      const std::vector<std::uint32_t> done = split_iteration(r, splits);
      for (const std::uint32_t v : done) add(v);
    }
  }

  struct PendingSplit {
    std::uint32_t v, w, t;  // the vertex, its new vertex's and triangles' slots
  };

  /// One iteration's splits of `vertices` (region r); returns the vertices whose nodes
  /// changed (both children of every split done), to split in the iterations before.
  std::vector<std::uint32_t> split_iteration(std::uint32_t r, std::vector<std::uint32_t>& vertices) {
    // In Morton order, cut into cells of about cell_splits splits.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(vertices.size());
    tbb::parallel_for(std::size_t{0}, vertices.size(),
                      [&](std::size_t i) { order[i] = {morton_of(s_.w.pos(vertices[i])), vertices[i]}; });
    std::sort(order.begin(), order.end());
    const auto n0 = static_cast<std::uint32_t>(s_.w.vertices());
    const auto t0 = static_cast<std::uint32_t>(s_.w.triangles());
    const auto count = static_cast<std::uint32_t>(order.size());
    std::vector<PendingSplit> splits(count);
    for (std::uint32_t k = 0; k < count; ++k) splits[k] = {order[k].second, n0 + k, t0 + 2 * k};
    for (std::uint32_t k = 0; k < count; ++k) add_vertex(kNoNode, r);
    s_.w.vertex.resize(s_.w.vertex.size() + 6 * std::size_t{count}, kNoVertex);
    s_.w.opposite.resize(s_.w.opposite.size() + 6 * std::size_t{count}, kNoCorner);
    std::vector<PendingSplit> deferred;
    const std::size_t cells = count < params_.parallel_min_splits ? 0 : (count + params_.cell_splits - 1) / params_.cell_splits;
    if (cells < 2) {
      deferred = std::move(splits);
    } else {
      // Cell c holds the codes from bounds[c] (the first split's code of the cell) on.
      std::vector<std::uint64_t> bounds(cells);
      for (std::size_t c = 0; c < cells; ++c) bounds[c] = order[c * count / cells].first;
      cell_of_.resize(s_.w.vertices());
      tbb::parallel_for(std::size_t{0}, s_.w.vertices(), [&](std::size_t v) {
        const std::uint64_t code = v < n0 ? morton_of(s_.w.pos(static_cast<std::uint32_t>(v))) : order[v - n0].first;
        const auto at = std::upper_bound(bounds.begin(), bounds.end(), code) - bounds.begin();
        cell_of_[v] = static_cast<std::uint32_t>(std::max<std::ptrdiff_t>(0, at - 1));
      });
      std::vector<std::vector<PendingSplit>> left(cells);
      std::vector<replay::SplitStats> stats(cells);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1), [&](const auto& range) {
        for (std::size_t c = range.begin(); c < range.end(); ++c) {
          replay::VertexSplitter s(s_.w);
          replay::Region cell;
          cell.frontier = &s_.frontier;
          cell.cell_of = &cell_of_;
          cell.cell = static_cast<std::uint32_t>(c);
          for (std::size_t k = c * count / cells; k < (c + 1) * count / cells; ++k)
            if (!split(s, splits[k], &cell)) left[c].push_back(splits[k]);
          stats[c] = s.stats();
        }
      });
      for (std::size_t c = 0; c < cells; ++c) {
        deferred.insert(deferred.end(), left[c].begin(), left[c].end());
        s_.cell_stats += stats[c];
      }
      s_.retried += deferred.size();
    }
    for (const PendingSplit& p : deferred) {
      if (!split(splitter_, p, &walls_)) ++s_.walled;  // its star reaches beyond memory: the node stays merged
    }
    std::vector<std::uint32_t> changed;
    changed.reserve(2 * std::size_t{count});
    for (const PendingSplit& p : splits.empty() ? deferred : splits) {
      changed.push_back(p.v);
      if (s_.w.vertex_corner[p.w] != kNoCorner) changed.push_back(p.w);
    }
    return changed;
  }

  bool split(replay::VertexSplitter& s, const PendingSplit& p, const replay::Region* region) {
    const std::optional<Merge> merge = graph_.merge_of(s_.w.node[p.v].value);
    if (!merge) throw input_error(merges_path_.string(), "node " + std::to_string(s_.w.node[p.v].value) + " has no merge");
    return s.split(p.v, replay::compact(NodeId{merge->a}), replay::compact(NodeId{merge->b}), p.w, p.t, region);
  }

  /// Writes and drops the triangles further than kKeptRings rings from every vertex of a
  /// region after r (all of them after the last region).
  void stream_out(std::uint32_t r) {
    const std::size_t nv = s_.w.vertices(), nt = s_.w.triangles();
    std::vector<std::uint8_t> near(nv, 0);  // 1: unfinished, 2: a ring from one, ...
    tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) { near[v] = s_.owner[v] > r ? 1 : 0; });
    replay::mark_rings(s_.w, near, kKeptRings);
    std::vector<std::uint32_t> finished;
    for (std::uint32_t t = 0; t < nt; ++t) {
      if (s_.w.hole(t)) continue;
      const std::uint32_t* tv = &s_.w.vertex[3 * t];
      if (near[tv[0]] == 0 && near[tv[1]] == 0 && near[tv[2]] == 0) finished.push_back(t);
    }
    // In Morton order of their centres: consecutive triangles of the output are neighbours.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(finished.size());
    tbb::parallel_for(std::size_t{0}, finished.size(),
                      [&](std::size_t i) { order[i] = {morton_of(centre(finished[i])), finished[i]}; });
    tbb::parallel_sort(order.begin(), order.end());
    s_.folds += tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, order.size()), std::uint64_t{0},
        [&](const auto& range, std::uint64_t n) {
          for (std::size_t i = range.begin(); i < range.end(); ++i) n += replay::detail::folded(s_.w, order[i].second) ? 1 : 0;
          return n;
        },
        std::plus<>());
    emit(order);
    for (const std::uint32_t t : finished) s_.w.vertex[3 * t] = kNoVertex;  // a hole now
    for (const std::uint32_t t : finished) {
      for (std::uint32_t c = 3 * t; c < 3 * t + 3; ++c) {
        const std::uint32_t o = s_.w.opposite[c];
        if (o == kNoCorner || s_.w.hole(o / 3)) continue;
        s_.w.opposite[o] = kNoCorner;  // a frontier edge of what stays
        ++s_.frontier[s_.w.vertex[CornerMesh::next(o)]], ++s_.frontier[s_.w.vertex[CornerMesh::prev(o)]];
      }
    }
  }

  /// Writes the triangles (in this order) and, before, each vertex the first time one uses it.
  void emit(const std::vector<std::pair<std::uint64_t, std::uint32_t>>& order) {
    std::vector<std::uint32_t> fresh;
    std::vector<StagedFace> faces(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = s_.w.vertex[3 * order[i].second + k];
        if (s_.out_id[v] == kNoVertex) {
          if (out_.vertices() + fresh.size() >= kNoVertex)
            throw resource_error("the streamed replay: too many vertices for 32-bit numbers");
          s_.out_id[v] = static_cast<std::uint32_t>(out_.vertices() + fresh.size());
          fresh.push_back(v);
        }
        faces[i].v[k] = s_.out_id[v];
      }
    }
    std::vector<StagedVertex> records(fresh.size());
    tbb::parallel_for(std::size_t{0}, fresh.size(), [&](std::size_t i) {
      const Vec3 p = grid_.origin() + s_.w.pos(fresh[i]);
      const std::uint64_t node = s_.w.node[fresh[i]].value;
      records[i] = {p.x, p.y, p.z, node < leaves_ ? grid_.record(node).index : kNoInputIndex};
    });
    for (const StagedVertex& v : records) {
      s_.leaf_vertices += v.input_index != kNoInputIndex ? 1 : 0;
      out_.vertex(v);
    }
    for (const StagedFace& f : faces) out_.face(f);
  }

  Vec3 centre(std::uint32_t t) const {
    return (s_.w.pos(s_.w.vertex[3 * t]) + s_.w.pos(s_.w.vertex[3 * t + 1]) + s_.w.pos(s_.w.vertex[3 * t + 2])) / 3.0;
  }
  std::uint64_t morton_of(const Vec3& p) const {  // clamped: a leaf can lie beyond the reduced mesh
    return morton_code({std::clamp(p.x, bounds_.min.x, bounds_.max.x), std::clamp(p.y, bounds_.min.y, bounds_.max.y),
                        std::clamp(p.z, bounds_.min.z, bounds_.max.z)},
                       bounds_);
  }

  /// Drops the holes and the vertices no triangle in memory uses any more.
  void compact() { replay::compact_corner_mesh(s_.w, {&s_.owner, &s_.frontier, &s_.out_id}, s_.w_of_v0, s_.w_of_t0); }

  /// The state after `regions` regions into one of the two state files (the other keeps the
  /// previous checkpoint's), the staged files flushed, then the caller's record of it.
  void checkpoint(std::uint32_t regions, const StreamedReplayCheckpoints& checkpoints) {
    out_.flush();
    s_.regions_done = regions;
    s_.splitter_stats = splitter_.stats();
    s_.staged = out_.so_far();
    const std::filesystem::path& file = checkpoints.state_files[regions % 2];
    replay::save_streamed_state(file, s_);
    checkpoints.region_done(regions, file);
  }

  std::size_t bytes_in_memory() const {
    return s_.w.node.capacity() * 4 + s_.w.vertex_corner.capacity() * 4 + s_.w.vertex.capacity() * 4 +
           s_.w.opposite.capacity() * 4 + (s_.owner.capacity() + s_.frontier.capacity() + s_.out_id.capacity()) * 4;
  }

  CornerMesh& m0_;
  const MergeGraphReader& graph_;
  const std::filesystem::path merges_path_;
  const std::uint64_t leaves_;
  const DiskGrid& grid_;
  StagedMeshWriter& out_;
  const StreamedReplayParams params_;
  std::vector<std::uint32_t> region_of_, region_start_;  // per reduced vertex; first vertex per region
  std::vector<std::uint8_t> seen_;  // per reduced vertex
  replay::StreamedState s_;  // what a checkpoint saves
  replay::Region walls_;
  replay::VertexSplitter splitter_{s_.w};  // sequential splits (with walls) and the unfolding
  std::vector<std::uint32_t> cell_of_;     // per vertex in memory: its cell in an iteration's parallel round
  Bounds bounds_;
};

}  // namespace

StagedMesh replay_streamed(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                           const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file,
                           const StreamedReplayParams& params, ReplayStats* stats_out, StreamedReplayStats* streamed,
                           const std::vector<std::uint64_t>* left_out, const StreamedReplayCheckpoints& checkpoints) {
  const MergeGraphReader graph(decimation.merges);
  const io::MappedFile node_map(decimation.nodes);
  if (node_map.size() / sizeof(GraphNode) >= kNoNode.value)
    throw resource_error(decimation.nodes.string() + ": too many merge graph nodes for the replay");
  const std::uint64_t leaves = decimation.leaves;
  replay::ReducedTable table = replay::reduced_table(reduced, decimation, node_map, left_out);
  replay::reorder_spatially(table.m);  // Morton order: regions are runs of it
  replay::StreamedState state;  // fresh, or a checkpoint's (load_streamed_state logs it)
  if (!checkpoints.resume_from.empty())
    replay::load_streamed_state(checkpoints.resume_from, state, table.m.vertices(), table.m.triangles());
  StagedMeshWriter out(vertices_file, faces_file, state.regions_done > 0 ? &state.staged : nullptr);
  StreamedReplay replay(table.m, graph, decimation.merges, leaves, grid, out, params, std::move(state));
  replay.run(checkpoints);
  StagedMesh staged = out.finish();
  const replay::StreamedState& st = replay.state();
  replay::SplitStats all = table.stats;
  all += replay.split_stats();
  if (stats_out) {
    *stats_out = {staged.vertex_count, staged.face_count, all.splits, st.retried, st.retried, all.flips, all.blocked_flips,
                  all.unfold_flips, all.boundary_growths, all.walk_blocked, all.swapped_children, all.sector_misses,
                  st.folds, leaves - std::min<std::uint64_t>(leaves, st.leaf_vertices),
                  table.rejoined.joined, table.rejoined.not_placed, replay::leaves_under(left_out, decimation, node_map),
                  static_cast<double>(st.peak_bytes) / static_cast<double>(std::max<std::uint64_t>(1, st.peak_vertices))};
  }
  if (streamed) *streamed = {replay.regions(), st.walled, st.peak_vertices, st.peak_triangles};
  return staged;
}

}  // namespace crust
