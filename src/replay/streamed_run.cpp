// The streamed replay's run over its regions (streamed_run.hpp).
#include "replay/streamed_run.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/util/error.hpp"
#include "crust/util/morton.hpp"
#include "replay/replay_setup.hpp"

namespace crust::replay {

StreamedReplay::StreamedReplay(CornerMesh& m0, const MergeGraphReader& graph, const std::filesystem::path& merges_path,
                               std::uint64_t leaves, const Vec3& origin, InputIndexOf input_index,
                               StagedMeshWriter& out, const StreamedReplayParams& params, StreamedState state,
                               PartRange part)
    : m0_(m0), graph_(graph), merges_path_(merges_path), leaves_(leaves), origin_(origin),
      input_index_(std::move(input_index)), out_(out), params_(params), part_(part), s_(std::move(state)) {
  s_.w.nodes = m0.nodes;
  walls_ = bounded({});
  walls_.walls = true;
  splitter_.restore_stats(s_.splitter_stats);
  for (std::uint32_t u = 0; u < m0_.vertices(); ++u)
    if (m0_.node[u] != kNoNode) bounds_.extend(m0_.pos(u));
  if (bounds_.empty()) bounds_.extend({0, 0, 0});
  region_start_ = region_starts(m0_, params_.region_points, region_of_);
}

/// `r` confined to the vertices with their whole star in memory and, for a part, to its own.
Region StreamedReplay::bounded(Region r) const {
  r.frontier = &s_.frontier;
  if (part_.defer) r.owner = &s_.owner, r.owned_lo = part_.first, r.owned_hi = part_.end;
  return r;
}

void StreamedReplay::run(const StreamedReplayCheckpoints& checkpoints) {
  if (s_.regions_done == 0) {
    s_.w_of_v0.assign(m0_.vertices(), kNoVertex);
    s_.w_of_t0.assign(m0_.triangles(), kNoVertex);
    s_.loaded.assign(m0_.triangles(), 0);
  } else if (s_.regions_done > regions()) {
    throw input_error(checkpoints.resume_from.string(), "a replay checkpoint after region " +
                                                            std::to_string(s_.regions_done) + " of " +
                                                            std::to_string(regions()));
  }
  const auto end = static_cast<std::uint32_t>(std::min<std::uint64_t>(part_.end, regions()));
  for (std::uint32_t r = std::max(s_.regions_done, part_.first); r < end; ++r) {
    load(r);
    std::vector<std::uint32_t> vertices;
    for (std::uint32_t u = region_start_[r]; u < region_start_[r + 1]; ++u)
      if (s_.w_of_v0[u] != kNoVertex) vertices.push_back(s_.w_of_v0[u]);
    split_vertices(r, vertices);
    splitter_.unfold_all(&walls_);
    note_peaks();
    stream_out(r);
    compact();
    if (checkpoints.region_done) checkpoint(r + 1, checkpoints);
  }
}

void StreamedReplay::finish_border() {
  const auto r = static_cast<std::uint32_t>(regions());  // every vertex's owner: one past the last region
  std::vector<std::uint32_t> vertices(s_.w.vertices());
  for (std::uint32_t v = 0; v < vertices.size(); ++v) vertices[v] = v;
  split_vertices(r, vertices);
  splitter_.unfold_all(&walls_);
  note_peaks();
  stream_out(r);
  compact();
}

void StreamedReplay::note_peaks() {
  s_.peak_vertices = std::max<std::uint64_t>(s_.peak_vertices, s_.w.vertices());
  s_.peak_triangles = std::max<std::uint64_t>(s_.peak_triangles, s_.w.triangles());
  s_.peak_bytes = std::max(s_.peak_bytes, bytes_in_memory());
}

RunTotals StreamedReplay::totals() const {
  RunTotals t{s_.cell_stats, s_.retried, s_.walled, deferred_, s_.folds, s_.leaf_vertices, s_.peak_vertices,
              s_.peak_triangles, s_.peak_bytes};
  t.splits += splitter_.stats();
  return t;
}

RunTotals& RunTotals::operator+=(const RunTotals& o) {
  splits += o.splits;
  retried += o.retried, walled += o.walled, deferred += o.deferred, folds += o.folds, leaf_vertices += o.leaf_vertices;
  peak_vertices = std::max(peak_vertices, o.peak_vertices);
  peak_triangles = std::max(peak_triangles, o.peak_triangles);
  peak_bytes = std::max(peak_bytes, o.peak_bytes);
  return *this;
}

/// Loads every reduced triangle within margin_rings rings of region r's vertices.
void StreamedReplay::load(std::uint32_t r) {
  std::vector<std::uint32_t> ring;
  for (std::uint32_t u = region_start_[r]; u < region_start_[r + 1]; ++u) ring.push_back(u);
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

std::uint32_t StreamedReplay::vertex_for(std::uint32_t u) {
  if (s_.w_of_v0[u] != kNoVertex) return s_.w_of_v0[u];
  const auto v = static_cast<std::uint32_t>(s_.w.vertices());
  add_vertex(m0_.node[u], region_of_[u]);
  s_.w_of_v0[u] = v;
  return v;
}

void StreamedReplay::add_vertex(CompactNodeId node, std::uint32_t region) {
  s_.w.node.push_back(node);
  s_.w.vertex_corner.push_back(kNoCorner);
  s_.owner.push_back(region);
  s_.frontier.push_back(0);
  s_.out_id.push_back(kNoVertex);
}

/// Reduced triangle t0 into memory, linked to its loaded neighbours; edges to those not
/// loaded yet are frontier edges (kNoCorner, counted at both ends).
void StreamedReplay::load_triangle(std::uint32_t t0) {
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

/// Splits `vertices` (in memory, of region r) down to their leaves, iterations backwards.
void StreamedReplay::split_vertices(std::uint32_t r, const std::vector<std::uint32_t>& vertices) {
  std::vector<std::vector<std::uint32_t>> pending(graph_.iterations());  // vertices per iteration of their node
  const auto add = [&](std::uint32_t v) {
    if (s_.w.node[v] == kNoNode || s_.w.node[v].value < leaves_) return;
    const std::optional<std::size_t> it = graph_.iteration_of(s_.w.node[v].value);
    if (!it) throw input_error(merges_path_.string(), "node " + std::to_string(s_.w.node[v].value) + " has no merge");
    pending[*it].push_back(v);
  };
  for (const std::uint32_t v : vertices) add(v);
  for (std::size_t it = pending.size(); it-- > 0;) {
    std::vector<std::uint32_t> splits = std::move(pending[it]);
    if (splits.empty()) continue;
    const std::vector<std::uint32_t> done = split_iteration(r, splits);
    for (const std::uint32_t v : done) add(v);
  }
}

/// One iteration's splits of `vertices` (region r); returns the vertices whose nodes
/// changed (both children of every split done), to split in the iterations before. In
/// Morton order, cut into cells of about cell_splits splits that run in parallel, each
/// confined to the triangles whose vertices are in its cell and have their whole star in
/// memory; those that reach outside it run afterwards one after another, with walls only
/// where memory ends (and, in a part, at other parts' vertices). The cells depend on the
/// positions only, so the result does not depend on the threads.
std::vector<std::uint32_t> StreamedReplay::split_iteration(std::uint32_t r, std::vector<std::uint32_t>& vertices) {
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
      if (v < n0 && s_.w.node[v] == kNoNode) {  // the slot of a split not done: in no triangle
        cell_of_[v] = 0;
        return;
      }
      const std::uint64_t code = v < n0 ? morton_of(s_.w.pos(static_cast<std::uint32_t>(v))) : order[v - n0].first;
      const auto at = std::upper_bound(bounds.begin(), bounds.end(), code) - bounds.begin();
      cell_of_[v] = static_cast<std::uint32_t>(std::max<std::ptrdiff_t>(0, at - 1));
    });
    std::vector<std::vector<PendingSplit>> left(cells);
    std::vector<SplitStats> stats(cells);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1), [&](const auto& range) {
      for (std::size_t c = range.begin(); c < range.end(); ++c) {
        VertexSplitter s(s_.w);
        Region cell;
        cell.cell_of = &cell_of_;
        cell.cell = static_cast<std::uint32_t>(c);
        cell = bounded(cell);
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
    // Its star reaches beyond memory (the node stays merged), or in a part, into another
    // part's triangles (the border replay splits it).
    if (!split(splitter_, p, &walls_)) ++(part_.defer ? deferred_ : s_.walled);
  }
  std::vector<std::uint32_t> changed;
  changed.reserve(2 * std::size_t{count});
  for (const PendingSplit& p : splits.empty() ? deferred : splits) {
    changed.push_back(p.v);
    if (s_.w.vertex_corner[p.w] != kNoCorner) changed.push_back(p.w);
  }
  return changed;
}

bool StreamedReplay::split(VertexSplitter& s, const PendingSplit& p, const Region* region) {
  const std::optional<Merge> merge = graph_.merge_of(s_.w.node[p.v].value);
  if (!merge) throw input_error(merges_path_.string(), "node " + std::to_string(s_.w.node[p.v].value) + " has no merge");
  return s.split(p.v, replay::compact(NodeId{merge->a}), replay::compact(NodeId{merge->b}), p.w, p.t, region);
}

std::size_t StreamedReplay::bytes_in_memory() const {
  return s_.w.node.capacity() * 4 + s_.w.vertex_corner.capacity() * 4 + s_.w.vertex.capacity() * 4 +
         s_.w.opposite.capacity() * 4 + (s_.owner.capacity() + s_.frontier.capacity() + s_.out_id.capacity()) * 4;
}

std::uint64_t StreamedReplay::morton_of(const Vec3& p) const {  // clamped: a leaf can lie beyond the reduced mesh
  return morton_code({std::clamp(p.x, bounds_.min.x, bounds_.max.x), std::clamp(p.y, bounds_.min.y, bounds_.max.y),
                      std::clamp(p.z, bounds_.min.z, bounds_.max.z)},
                     bounds_);
}

}  // namespace crust::replay
