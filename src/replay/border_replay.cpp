// A streamed replay in parts and its border replay (border_replay.hpp).
#include "replay/border_replay.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "crust/util/binary_archive.hpp"
#include "crust/util/error.hpp"
#include "replay/replay_setup.hpp"

namespace crust::replay {

namespace {

constexpr char kTag[8] = {'c', 'r', 'u', 's', 't', 'R', 'B', '1'};

template <class Archive, class R>
void fields(Archive& a, R& r) {
  a.array(r.key);
  a.array(r.node);
  a.array(r.out_id);
  a.array(r.frontier);
  a.array(r.own);
  a.array(r.corners);
  a.finish();
}

struct KeyTriple {
  std::array<std::uint64_t, 3> k;
  bool operator==(const KeyTriple&) const = default;
};
struct KeyTripleHash {
  std::size_t operator()(const KeyTriple& t) const {
    return std::hash<std::uint64_t>()(t.k[0] * 0x9e3779b97f4a7c15ULL ^ t.k[1] * 0xc2b2ae3d27d4eb4fULL ^ t.k[2]);
  }
};

/// The triangle's keys rotated to start at the smallest (the orientation kept).
KeyTriple canonical(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (b < a && b < c) return {{b, c, a}};
  if (c < a && c < b) return {{c, a, b}};
  return {{a, b, c}};
}

}  // namespace

Remainder remainder_of(const StreamedReplay& part, std::uint32_t part_number) {
  const StreamedState& s = part.state();
  const std::size_t nv = s.w.vertices();
  std::vector<std::uint64_t> key(nv);
  for (std::uint32_t v = 0; v < nv; ++v) key[v] = kNewVertexKey | std::uint64_t{part_number} << 32 | v;
  for (std::uint32_t u = 0; u < s.w_of_v0.size(); ++u)
    if (s.w_of_v0[u] != kNoVertex) key[s.w_of_v0[u]] = u;
  Remainder r;
  std::vector<std::uint32_t> index(nv, kNoVertex);
  for (std::uint32_t t = 0; t < s.w.triangles(); ++t) {
    if (s.w.hole(t)) continue;
    const std::uint32_t* tv = &s.w.vertex[3 * t];
    if (part.barred(tv[0]) && part.barred(tv[1]) && part.barred(tv[2])) continue;  // its own part's
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = tv[k];
      if (index[v] == kNoVertex) {
        index[v] = static_cast<std::uint32_t>(r.key.size());
        r.key.push_back(key[v]);
        r.node.push_back(s.w.node[v].value);
        r.out_id.push_back(s.out_id[v]);
        r.frontier.push_back(s.frontier[v]);
        r.own.push_back(part.barred(v) ? 0 : 1);
      }
      r.corners.push_back(index[v]);
    }
  }
  return r;
}

void save_remainder(const std::filesystem::path& path, const Remainder& r) {
  ArchiveWriter a(path, kTag, "border remainder of a replay part");
  fields(a, r);
}

Remainder load_remainder(const std::filesystem::path& path) {
  ArchiveReader a(path, kTag);
  Remainder r;
  fields(a, r);
  const std::size_t n = r.key.size();
  if (r.node.size() != n || r.out_id.size() != n || r.frontier.size() != n || r.own.size() != n ||
      r.corners.size() % 3 != 0 || std::any_of(r.corners.begin(), r.corners.end(), [&](std::uint32_t v) { return v >= n; }))
    throw input_error(path.string(), "a border remainder whose arrays do not match");
  return r;
}

std::vector<std::uint32_t> part_cuts(const CornerMesh& m0, const std::vector<std::uint32_t>& region_start,
                                     std::uint32_t parts) {
  const std::size_t regions = region_start.size() - 1;
  std::vector<std::uint64_t> weight(regions, 0);
  std::uint64_t total = 0;
  for (std::size_t r = 0; r < regions; ++r) {
    for (std::uint32_t u = region_start[r]; u < region_start[r + 1]; ++u)
      weight[r] += m0.node[u] == kNoNode ? 0 : m0.nodes[m0.node[u].value].weight;
    total += weight[r];
  }
  // Region r goes to the part its weight's middle falls in.
  std::vector<std::uint32_t> cuts(parts + 1, static_cast<std::uint32_t>(regions));
  cuts[0] = 0;
  std::uint64_t before = 0;
  std::uint32_t p = 0;
  for (std::size_t r = 0; r < regions; ++r) {
    const double middle = static_cast<double>(before) + 0.5 * static_cast<double>(weight[r]);
    const auto part = static_cast<std::uint32_t>(std::min<double>(
        parts - 1, middle * parts / static_cast<double>(std::max<std::uint64_t>(1, total))));
    while (p < part) cuts[++p] = static_cast<std::uint32_t>(r);
    before += weight[r];
  }
  return cuts;
}

StreamedState border_state(const std::vector<Remainder>& parts, const std::vector<std::uint64_t>& vertex_offsets,
                           std::uint32_t region, std::size_t reduced_vertices, std::size_t reduced_triangles) {
  StreamedState s;
  CornerMesh& w = s.w;
  std::unordered_map<std::uint64_t, std::uint32_t> slot;  // key -> vertex in memory
  std::vector<std::uint8_t> has_own;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const Remainder& r = parts[p];
    for (std::size_t i = 0; i < r.key.size(); ++i) {
      auto [at, fresh] = slot.try_emplace(r.key[i], static_cast<std::uint32_t>(w.vertices()));
      if (fresh) {
        w.node.push_back(CompactNodeId{r.node[i]});
        w.vertex_corner.push_back(kNoCorner);
        s.owner.push_back(region);
        s.frontier.push_back(r.frontier[i]);
        s.out_id.push_back(kNoVertex);
        has_own.push_back(0);
      }
      if (!r.own[i]) continue;
      const std::uint32_t v = at->second;
      if (has_own[v]) throw std::logic_error("border replay: a vertex owned by two parts");
      has_own[v] = 1;
      w.node[v] = CompactNodeId{r.node[i]};
      s.frontier[v] = r.frontier[i];
      s.out_id[v] = r.out_id[i] == kNoVertex ? kNoVertex : static_cast<std::uint32_t>(r.out_id[i] + vertex_offsets[p]);
    }
  }
  if (std::find(has_own.begin(), has_own.end(), 0) != has_own.end())
    throw std::logic_error("border replay: a vertex no part owns");
  std::unordered_set<KeyTriple, KeyTripleHash> across;
  for (const Remainder& r : parts) {
    for (std::size_t c = 0; c < r.corners.size(); c += 3) {
      const std::uint32_t* tv = &r.corners[c];
      if (!(r.own[tv[0]] && r.own[tv[1]] && r.own[tv[2]]) &&
          !across.insert(canonical(r.key[tv[0]], r.key[tv[1]], r.key[tv[2]])).second)
        continue;  // a triangle across parts, taken already
      for (int k = 0; k < 3; ++k) w.vertex.push_back(slot.at(r.key[tv[k]]));
    }
  }
  // Linked across the edges both sides hold; the rest are boundaries or frontier edges (the
  // parts' counts at their vertices say which).
  w.opposite.assign(w.vertex.size(), kNoCorner);
  std::unordered_map<std::uint64_t, std::uint32_t> edge;  // (from, to) -> corner opposite it
  edge.reserve(w.vertex.size());
  for (std::uint32_t c = 0; c < w.vertex.size(); ++c) {
    const std::uint64_t from = w.vertex[CornerMesh::next(c)], to = w.vertex[CornerMesh::prev(c)];
    if (w.vertex_corner[w.vertex[c]] == kNoCorner) w.vertex_corner[w.vertex[c]] = c;
    const auto other = edge.find(to << 32 | from);
    if (other != edge.end() && w.opposite[other->second] == kNoCorner) {
      w.opposite[c] = other->second;
      w.opposite[other->second] = c;
    } else {
      edge.emplace(from << 32 | to, c);
    }
  }
  s.w_of_v0.assign(reduced_vertices, kNoVertex);
  for (const auto& [key, v] : slot)
    if (key < reduced_vertices) s.w_of_v0[key] = v;
  s.w_of_t0.assign(reduced_triangles, kNoVertex);
  s.loaded.assign(reduced_triangles, 1);
  s.regions_done = region;
  return s;
}

StreamedSetup::StreamedSetup(const Mesh& reduced, const DecimationResult& decimation,
                             const std::vector<std::uint64_t>* left_out)
    : graph(decimation.merges), node_map(decimation.nodes) {
  if (node_map.size() / sizeof(GraphNode) >= kNoNode.value)
    throw resource_error(decimation.nodes.string() + ": too many merge graph nodes for the replay");
  table = reduced_table(reduced, decimation, node_map, left_out);
  reorder_spatially(table.m);
}

void report_replay(const StagedMesh& staged, const StreamedSetup& setup, const RunTotals& t,
                   const DecimationResult& decimation, const std::vector<std::uint64_t>* left_out, ReplayStats* stats_out) {
  if (!stats_out) return;
  SplitStats all = setup.table.stats;
  all += t.splits;
  const std::uint64_t leaves = decimation.leaves;
  *stats_out = {staged.vertex_count, staged.face_count, all.splits, t.retried, t.retried, all.flips, all.blocked_flips,
                all.unfold_flips, all.boundary_growths, all.walk_blocked, all.swapped_children, all.sector_misses,
                t.folds, leaves - std::min<std::uint64_t>(leaves, t.leaf_vertices),
                setup.table.rejoined.joined, setup.table.rejoined.not_placed,
                leaves_under(left_out, decimation, setup.node_map),
                static_cast<double>(t.peak_bytes) / static_cast<double>(std::max<std::uint64_t>(1, t.peak_vertices))};
}

PartResult replay_part(const PartsInput& in, const std::vector<std::uint32_t>& cuts, std::uint32_t p,
                       const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file) {
  StagedMeshWriter out(vertices_file, faces_file);
  StreamedReplay run(in.m0, in.graph, in.merges_path, in.leaves, in.origin, in.input_index, out, in.params, {},
                     PartRange{cuts[p], cuts[p + 1], true});
  run.run({});
  PartResult result{out.finish(), remainder_of(run, p), run.totals()};
  return result;
}

RunTotals replay_border(const PartsInput& in, std::uint32_t regions, const std::vector<Remainder>& remainders,
                        const std::vector<std::uint64_t>& vertex_offsets, StagedMeshWriter& out) {
  StreamedState state = border_state(remainders, vertex_offsets, regions, in.m0.vertices(), in.m0.triangles());
  const std::uint64_t vertices = state.w.vertices();
  StreamedReplay border(in.m0, in.graph, in.merges_path, in.leaves, in.origin, in.input_index, out, in.params,
                        std::move(state));
  border.finish_border();
  RunTotals t = border.totals();
  t.peak_vertices = std::max(t.peak_vertices, vertices);
  return t;
}

void record_parts(StreamedReplayStats& s, std::uint64_t regions, std::uint64_t parts, const RunTotals& totals,
                  const RunTotals& border) {
  s.regions = regions;
  s.walled_splits = border.walled;
  s.peak_vertices_in_memory = totals.peak_vertices;
  s.peak_triangles_in_memory = totals.peak_triangles;
  s.parts = parts;
  s.deferred_splits = totals.deferred;
  s.border_vertices = border.peak_vertices;
}

}  // namespace crust::replay
