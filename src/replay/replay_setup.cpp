// The set-up both replays share (see replay_setup.hpp).
#include "replay/replay_setup.hpp"

#include <algorithm>

#include "crust/decimate/merge_graph.hpp"
#include "crust/util/error.hpp"

namespace crust::replay {

namespace {

/// The merge graph nodes of the reduced points that are no vertex of `reduced` (left out by
/// the extraction or the filters, or merged as duplicates) and not in `left_out`, in point
/// order.
std::vector<CompactNodeId> points_not_in(const Mesh& reduced, const DecimationResult& decimation,
                                                  const std::vector<std::uint64_t>* left_out) {
  std::vector<bool> present(decimation.reduced_nodes.size(), false);
  for (const std::uint64_t point : reduced.vertex_input_index)
    if (point < present.size()) present[point] = true;
  if (left_out)
    for (const std::uint64_t point : *left_out)
      if (point < present.size()) present[point] = true;  // not to be joined
  std::vector<CompactNodeId> out;
  for (std::size_t point = 0; point < present.size(); ++point)
    if (!present[point]) out.push_back(compact(decimation.reduced_nodes[point]));
  return out;
}

/// The median edge length of (up to 10,000 evenly spread) triangles of the corner table.
double median_edge_length(const CornerMesh& m) {
  std::vector<double> lengths;
  const std::size_t step = std::max<std::size_t>(1, m.triangles() / 10000);
  for (std::size_t t = 0; t < m.triangles(); t += step) {
    if (m.hole(static_cast<std::uint32_t>(t))) continue;
    lengths.push_back(norm(m.pos(m.vertex[3 * t + 1]) - m.pos(m.vertex[3 * t])));
  }
  if (lengths.empty()) return 0;
  std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2), lengths.end());
  return lengths[lengths.size() / 2];
}

}  // namespace

std::uint64_t leaves_under(const std::vector<std::uint64_t>* left_out, const DecimationResult& decimation,
                           const io::MappedFile& node_map) {
  const auto* nodes = static_cast<const GraphNode*>(node_map.data());
  const std::uint64_t node_count = node_map.size() / sizeof(GraphNode);
  std::uint64_t leaves = 0;
  if (!left_out) return 0;
  for (const std::uint64_t point : *left_out) {
    if (point >= decimation.reduced_nodes.size()) continue;
    const std::uint64_t node = decimation.reduced_nodes[point].value;
    if (node < node_count) leaves += nodes[node].weight;
  }
  return leaves;
}

ReducedTable reduced_table(const Mesh& reduced, const DecimationResult& decimation, const io::MappedFile& node_map,
                           const std::vector<std::uint64_t>* left_out) {
  // Positions are the merge graph's (relative to the first grid's origin): vertex v is at
  // node[node[v]], so the corner table holds no positions of its own.
  const std::uint64_t node_count = node_map.size() / sizeof(GraphNode);
  ReducedTable out;
  CornerMesh& m = out.m;
  m = build_corner_mesh(reduced);
  m.position = {};
  m.nodes = static_cast<const GraphNode*>(node_map.data());
  for (std::size_t v = 0; v < reduced.vertices.size(); ++v) {
    const std::uint64_t point = reduced.vertex_input_index[v];  // the reduced point it is
    if (point >= decimation.reduced_nodes.size() || decimation.reduced_nodes[point].value >= node_count)
      throw resource_error(decimation.nodes.string() + ": a reduced vertex has no merge graph node");
    m.node[v] = compact(decimation.reduced_nodes[point]);  // < node_count < kNoNode
  }
  out.rejoined = rejoin(m, points_not_in(reduced, decimation, left_out), 8 * median_edge_length(m), out.stats);
  return out;
}

std::vector<std::uint32_t> region_starts(const CornerMesh& m, std::uint64_t points, std::vector<std::uint32_t>& region_of) {
  region_of.assign(m.vertices(), 0);
  std::vector<std::uint32_t> starts{0};
  std::uint64_t weight = 0;
  for (std::uint32_t u = 0; u < m.vertices(); ++u) {
    const std::uint64_t w = m.node[u] == kNoNode ? 0 : m.nodes[m.node[u].value].weight;
    if (weight > 0 && weight + w > points) {
      starts.push_back(u);
      weight = 0;
    }
    weight += w;
    region_of[u] = static_cast<std::uint32_t>(starts.size() - 1);
  }
  starts.push_back(static_cast<std::uint32_t>(m.vertices()));
  return starts;
}

}  // namespace crust::replay
