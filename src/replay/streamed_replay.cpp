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
                 std::uint64_t leaves, const DiskGrid& grid, StagedMeshWriter& out, const StreamedReplayParams& params)
      : m0_(m0), graph_(graph), merges_path_(merges_path), leaves_(leaves), grid_(grid), out_(out), params_(params) {
    w_.nodes = m0.nodes;
    walls_.frontier = &frontier_;
    walls_.walls = true;
  }

  void run() {
    for (std::uint32_t u = 0; u < m0_.vertices(); ++u)
      if (m0_.node[u] != kNoNode) bounds_.extend(m0_.pos(u));
    if (bounds_.empty()) bounds_.extend({0, 0, 0});
    assign_regions();
    w_of_v0_.assign(m0_.vertices(), kNoVertex);
    w_of_t0_.assign(m0_.triangles(), kNoVertex);
    loaded_.assign(m0_.triangles(), 0);
    for (std::uint32_t r = 0; r < region_start_.size() - 1; ++r) {
      load(r);
      split_region(r);
      splitter_.unfold_all(&walls_);
      peak_vertices_ = std::max<std::uint64_t>(peak_vertices_, w_.vertices());
      peak_triangles_ = std::max<std::uint64_t>(peak_triangles_, w_.triangles());
      peak_bytes_ = std::max(peak_bytes_, bytes_in_memory());
      stream_out(r);
      compact();
    }
  }

  replay::SplitStats split_stats() const {
    replay::SplitStats all = cell_stats_;
    all += splitter_.stats();
    return all;
  }
  std::uint64_t retried() const { return retried_; }
  std::uint64_t regions() const { return region_start_.size() - 1; }
  std::uint64_t walled() const { return walled_; }
  std::uint64_t fold_overs() const { return folds_; }
  std::uint64_t leaf_vertices() const { return leaf_vertices_; }
  std::uint64_t peak_vertices() const { return peak_vertices_; }
  std::uint64_t peak_triangles() const { return peak_triangles_; }
  std::size_t peak_bytes() const { return peak_bytes_; }

 private:
  void assign_regions() { region_start_ = replay::region_starts(m0_, params_.region_points, region_of_); }

  /// The reduced triangles around reduced vertex u.
  template <class F>
  void each_triangle_of(std::uint32_t u, F&& f) const {
    const std::uint32_t start = m0_.vertex_corner[u];
    if (start == kNoCorner) return;
    std::uint32_t c = start;
    do {
      f(c / 3);
      c = m0_.swing(c);
    } while (c != kNoCorner && c != start);
    if (c == start) return;
    for (c = m0_.swing_back(start); c != kNoCorner && c != start; c = m0_.swing_back(c)) f(c / 3);
  }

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
        each_triangle_of(u, [&](std::uint32_t t0) {
          if (!loaded_[t0]) load_triangle(t0);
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
    if (w_of_v0_[u] != kNoVertex) return w_of_v0_[u];
    const auto v = static_cast<std::uint32_t>(w_.vertices());
    add_vertex(m0_.node[u], region_of_[u]);
    w_of_v0_[u] = v;
    return v;
  }
  void add_vertex(CompactNodeId node, std::uint32_t region) {
    w_.node.push_back(node);
    w_.vertex_corner.push_back(kNoCorner);
    owner_.push_back(region);
    frontier_.push_back(0);
    out_id_.push_back(kNoVertex);
  }

  /// Reduced triangle t0 into memory, linked to its loaded neighbours; edges to those not
  /// loaded yet are frontier edges (kNoCorner, counted at both ends).
  void load_triangle(std::uint32_t t0) {
    loaded_[t0] = 1;
    const auto t = static_cast<std::uint32_t>(w_.triangles());
    w_of_t0_[t0] = t;
    for (std::uint32_t k = 0; k < 3; ++k) w_.vertex.push_back(vertex_for(m0_.vertex[3 * t0 + k]));
    for (std::uint32_t k = 0; k < 3; ++k) w_.opposite.push_back(kNoCorner);
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t c = 3 * t + k;
      if (w_.vertex_corner[w_.vertex[c]] == kNoCorner) w_.vertex_corner[w_.vertex[c]] = c;
      const std::uint32_t o0 = m0_.opposite[3 * t0 + k];
      if (o0 == kNoCorner) continue;  // a boundary of the reduced mesh
      const std::uint32_t a = w_.vertex[CornerMesh::next(c)], b = w_.vertex[CornerMesh::prev(c)];
      if (loaded_[o0 / 3]) {
        // Its neighbour is untouched since it was loaded: a triangle with a frontier edge has
        // vertices without their whole star, which no split enters.
        const std::uint32_t o = 3 * w_of_t0_[o0 / 3] + o0 % 3;
        w_.opposite[c] = o;
        w_.opposite[o] = c;
        --frontier_[a], --frontier_[b];
      } else {
        ++frontier_[a], ++frontier_[b];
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
      if (w_.node[v] == kNoNode || w_.node[v].value < leaves_) return;
      const std::optional<std::size_t> it = graph_.iteration_of(w_.node[v].value);
      if (!it) throw input_error(merges_path_.string(), "node " + std::to_string(w_.node[v].value) + " has no merge");
      pending[*it].push_back(v);
    };
    for (std::uint32_t u = region_start_[r]; u < region_start_[r + 1]; ++u)
      if (w_of_v0_[u] != kNoVertex) add(w_of_v0_[u]);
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
                      [&](std::size_t i) { order[i] = {morton_of(w_.pos(vertices[i])), vertices[i]}; });
    std::sort(order.begin(), order.end());
    const auto n0 = static_cast<std::uint32_t>(w_.vertices());
    const auto t0 = static_cast<std::uint32_t>(w_.triangles());
    const auto count = static_cast<std::uint32_t>(order.size());
    std::vector<PendingSplit> splits(count);
    for (std::uint32_t k = 0; k < count; ++k) splits[k] = {order[k].second, n0 + k, t0 + 2 * k};
    for (std::uint32_t k = 0; k < count; ++k) add_vertex(kNoNode, r);
    w_.vertex.resize(w_.vertex.size() + 6 * std::size_t{count}, kNoVertex);
    w_.opposite.resize(w_.opposite.size() + 6 * std::size_t{count}, kNoCorner);
    std::vector<PendingSplit> deferred;
    const std::size_t cells = count < params_.parallel_min_splits ? 0 : (count + params_.cell_splits - 1) / params_.cell_splits;
    if (cells < 2) {
      deferred = std::move(splits);
    } else {
      // Cell c holds the codes from bounds[c] (the first split's code of the cell) on.
      std::vector<std::uint64_t> bounds(cells);
      for (std::size_t c = 0; c < cells; ++c) bounds[c] = order[c * count / cells].first;
      cell_of_.resize(w_.vertices());
      tbb::parallel_for(std::size_t{0}, w_.vertices(), [&](std::size_t v) {
        const std::uint64_t code = v < n0 ? morton_of(w_.pos(static_cast<std::uint32_t>(v))) : order[v - n0].first;
        const auto at = std::upper_bound(bounds.begin(), bounds.end(), code) - bounds.begin();
        cell_of_[v] = static_cast<std::uint32_t>(std::max<std::ptrdiff_t>(0, at - 1));
      });
      std::vector<std::vector<PendingSplit>> left(cells);
      std::vector<replay::SplitStats> stats(cells);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1), [&](const auto& range) {
        for (std::size_t c = range.begin(); c < range.end(); ++c) {
          replay::VertexSplitter s(w_);
          replay::Region cell;
          cell.frontier = &frontier_;
          cell.cell_of = &cell_of_;
          cell.cell = static_cast<std::uint32_t>(c);
          for (std::size_t k = c * count / cells; k < (c + 1) * count / cells; ++k)
            if (!split(s, splits[k], &cell)) left[c].push_back(splits[k]);
          stats[c] = s.stats();
        }
      });
      for (std::size_t c = 0; c < cells; ++c) {
        deferred.insert(deferred.end(), left[c].begin(), left[c].end());
        cell_stats_ += stats[c];
      }
      retried_ += deferred.size();
    }
    for (const PendingSplit& p : deferred) {
      if (!split(splitter_, p, &walls_)) ++walled_;  // its star reaches beyond memory: the node stays merged
    }
    std::vector<std::uint32_t> changed;
    changed.reserve(2 * std::size_t{count});
    for (const PendingSplit& p : splits.empty() ? deferred : splits) {
      changed.push_back(p.v);
      if (w_.vertex_corner[p.w] != kNoCorner) changed.push_back(p.w);
    }
    return changed;
  }

  bool split(replay::VertexSplitter& s, const PendingSplit& p, const replay::Region* region) {
    const std::optional<Merge> merge = graph_.merge_of(w_.node[p.v].value);
    if (!merge) throw input_error(merges_path_.string(), "node " + std::to_string(w_.node[p.v].value) + " has no merge");
    return s.split(p.v, replay::compact(NodeId{merge->a}), replay::compact(NodeId{merge->b}), p.w, p.t, region);
  }

  /// Writes and drops the triangles further than kKeptRings rings from every vertex of a
  /// region after r (all of them after the last region).
  void stream_out(std::uint32_t r) {
    const std::size_t nv = w_.vertices(), nt = w_.triangles();
    std::vector<std::uint8_t> near(nv, 0);  // 1: unfinished, 2: a ring from one, ...
    tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t v) { near[v] = owner_[v] > r ? 1 : 0; });
    replay::mark_rings(w_, near, kKeptRings);
    std::vector<std::uint32_t> finished;
    for (std::uint32_t t = 0; t < nt; ++t) {
      if (w_.hole(t)) continue;
      const std::uint32_t* tv = &w_.vertex[3 * t];
      if (near[tv[0]] == 0 && near[tv[1]] == 0 && near[tv[2]] == 0) finished.push_back(t);
    }
    // In Morton order of their centres: consecutive triangles of the output are neighbours.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(finished.size());
    tbb::parallel_for(std::size_t{0}, finished.size(),
                      [&](std::size_t i) { order[i] = {morton_of(centre(finished[i])), finished[i]}; });
    tbb::parallel_sort(order.begin(), order.end());
    folds_ += tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, order.size()), std::uint64_t{0},
        [&](const auto& range, std::uint64_t n) {
          for (std::size_t i = range.begin(); i < range.end(); ++i) n += replay::detail::folded(w_, order[i].second) ? 1 : 0;
          return n;
        },
        std::plus<>());
    emit(order);
    for (const std::uint32_t t : finished) w_.vertex[3 * t] = kNoVertex;  // a hole now
    for (const std::uint32_t t : finished) {
      for (std::uint32_t c = 3 * t; c < 3 * t + 3; ++c) {
        const std::uint32_t o = w_.opposite[c];
        if (o == kNoCorner || w_.hole(o / 3)) continue;
        w_.opposite[o] = kNoCorner;  // a frontier edge of what stays
        ++frontier_[w_.vertex[CornerMesh::next(o)]], ++frontier_[w_.vertex[CornerMesh::prev(o)]];
      }
    }
  }

  /// Writes the triangles (in this order) and, before, each vertex the first time one uses it.
  void emit(const std::vector<std::pair<std::uint64_t, std::uint32_t>>& order) {
    std::vector<std::uint32_t> fresh;
    std::vector<StagedFace> faces(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = w_.vertex[3 * order[i].second + k];
        if (out_id_[v] == kNoVertex) {
          if (out_.vertices() + fresh.size() >= kNoVertex)
            throw resource_error("the streamed replay: too many vertices for 32-bit numbers");
          out_id_[v] = static_cast<std::uint32_t>(out_.vertices() + fresh.size());
          fresh.push_back(v);
        }
        faces[i].v[k] = out_id_[v];
      }
    }
    std::vector<StagedVertex> records(fresh.size());
    tbb::parallel_for(std::size_t{0}, fresh.size(), [&](std::size_t i) {
      const Vec3 p = grid_.origin() + w_.pos(fresh[i]);
      const std::uint64_t node = w_.node[fresh[i]].value;
      records[i] = {p.x, p.y, p.z, node < leaves_ ? grid_.record(node).index : kNoInputIndex};
    });
    for (const StagedVertex& v : records) {
      leaf_vertices_ += v.input_index != kNoInputIndex ? 1 : 0;
      out_.vertex(v);
    }
    for (const StagedFace& f : faces) out_.face(f);
  }

  Vec3 centre(std::uint32_t t) const {
    return (w_.pos(w_.vertex[3 * t]) + w_.pos(w_.vertex[3 * t + 1]) + w_.pos(w_.vertex[3 * t + 2])) / 3.0;
  }
  std::uint64_t morton_of(const Vec3& p) const {  // clamped: a leaf can lie beyond the reduced mesh
    return morton_code({std::clamp(p.x, bounds_.min.x, bounds_.max.x), std::clamp(p.y, bounds_.min.y, bounds_.max.y),
                        std::clamp(p.z, bounds_.min.z, bounds_.max.z)},
                       bounds_);
  }

  /// Drops the holes and the vertices no triangle in memory uses any more.
  void compact() { replay::compact_corner_mesh(w_, {&owner_, &frontier_, &out_id_}, w_of_v0_, w_of_t0_); }

  std::size_t bytes_in_memory() const {
    return w_.node.capacity() * 4 + w_.vertex_corner.capacity() * 4 + w_.vertex.capacity() * 4 +
           w_.opposite.capacity() * 4 + (owner_.capacity() + frontier_.capacity() + out_id_.capacity()) * 4;
  }

  CornerMesh& m0_;
  const MergeGraphReader& graph_;
  const std::filesystem::path merges_path_;
  const std::uint64_t leaves_;
  const DiskGrid& grid_;
  StagedMeshWriter& out_;
  const StreamedReplayParams params_;
  std::vector<std::uint32_t> region_of_, region_start_;  // per reduced vertex; first vertex per region
  std::vector<std::uint32_t> w_of_v0_, w_of_t0_;         // reduced vertex, triangle -> in memory
  std::vector<std::uint8_t> loaded_, seen_;              // per reduced triangle; per reduced vertex
  CornerMesh w_;
  std::vector<std::uint32_t> owner_, frontier_, out_id_;  // per vertex in memory
  replay::Region walls_;
  replay::VertexSplitter splitter_{w_};  // sequential splits (with walls) and the unfolding
  replay::SplitStats cell_stats_;          // of the parallel cells
  std::vector<std::uint32_t> cell_of_;     // per vertex in memory: its cell in an iteration's parallel round
  Bounds bounds_;
  std::uint64_t walled_ = 0, retried_ = 0, folds_ = 0, leaf_vertices_ = 0, peak_vertices_ = 0, peak_triangles_ = 0;
  std::size_t peak_bytes_ = 0;
};

}  // namespace

StagedMesh replay_streamed(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                           const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file,
                           const StreamedReplayParams& params, ReplayStats* stats_out, StreamedReplayStats* streamed,
                           const std::vector<std::uint64_t>* left_out) {
  const MergeGraphReader graph(decimation.merges);
  const io::MappedFile node_map(decimation.nodes);
  if (node_map.size() / sizeof(GraphNode) >= kNoNode.value)
    throw resource_error(decimation.nodes.string() + ": too many merge graph nodes for the replay");
  const std::uint64_t leaves = decimation.leaves;
  replay::ReducedTable table = replay::reduced_table(reduced, decimation, node_map, left_out);
  replay::reorder_spatially(table.m);  // Morton order: regions are runs of it
  StagedMeshWriter out(vertices_file, faces_file);
  StreamedReplay replay(table.m, graph, decimation.merges, leaves, grid, out, params);
  replay.run();
  StagedMesh staged = out.finish();
  replay::SplitStats all = table.stats;
  all += replay.split_stats();
  spdlog::debug("streamed replay: {} regions, at most {} vertices and {} triangles in memory, {} splits walled",
                replay.regions(), replay.peak_vertices(), replay.peak_triangles(), replay.walled());
  if (stats_out) {
    *stats_out = {staged.vertex_count, staged.face_count, all.splits, replay.retried(), replay.retried(), all.flips, all.blocked_flips,
                  all.unfold_flips, all.boundary_growths, all.walk_blocked, all.swapped_children, all.sector_misses,
                  replay.fold_overs(), leaves - std::min<std::uint64_t>(leaves, replay.leaf_vertices()),
                  table.rejoined.joined, table.rejoined.not_placed, replay::leaves_under(left_out, decimation, node_map),
                  static_cast<double>(replay.peak_bytes()) / static_cast<double>(std::max<std::uint64_t>(1, replay.peak_vertices()))};
  }
  if (streamed) *streamed = {replay.regions(), replay.walled(), replay.peak_vertices(), replay.peak_triangles()};
  return staged;
}

}  // namespace crust
