// Internal: the mesh during the replay, as a corner table in flat arrays (56 bytes per vertex
// when the positions are the merge graph's): for corner c of triangle c / 3, vertex[c] and
// opposite[c], the corner across the edge facing c (kNoCorner on a boundary); one corner per
// vertex; positions as float32 relative to an origin, either per vertex or, during the replay,
// those of each vertex's merge graph node (nodes.bin, mapped). Triangles keep the orientation
// they were given. Slots can be holes (preassigned, unused): a vertex with node kNoNode, a
// triangle with vertex kNoVertex; reorder_spatially drops them.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "crust/decimate/merge_graph.hpp"
#include "crust/util/types.hpp"

namespace crust::replay {

/// A merge graph node as the corner table keeps it: the NodeId narrowed to 32 bits (checked
/// once, where the table is filled), a type of its own so that a node is never taken for a
/// vertex number.
using CompactNodeId = StrongId<struct CompactNodeTag, std::uint32_t>;

inline constexpr std::uint32_t kNoCorner = 0xffffffffu;
inline constexpr std::uint32_t kNoVertex = 0xffffffffu;       // a hole in the triangle slots
inline constexpr CompactNodeId kNoNode{0xffffffffu};         // a hole in the vertex slots

/// The compact id of `node`, or kNoNode when it does not fit 32 bits.
inline CompactNodeId compact(NodeId node) {
  return node.value < kNoNode.value ? CompactNodeId{static_cast<std::uint32_t>(node.value)} : kNoNode;
}

struct CornerMesh {
  std::vector<Vec3> position;              // per vertex (relative to the centre), unless `nodes` is set
  const GraphNode* nodes = nullptr;        // else the position of vertex v is nodes[node[v]]
  std::vector<CompactNodeId> node;         // per vertex: the merge graph node it stands for
  std::vector<std::uint32_t> vertex_corner;  // per vertex: one of its corners
  std::vector<std::uint32_t> vertex;       // per corner
  std::vector<std::uint32_t> opposite;     // per corner

  static std::uint32_t next(std::uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
  static std::uint32_t prev(std::uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }
  std::size_t vertices() const { return node.size(); }
  std::size_t triangles() const { return vertex.size() / 3; }
  bool hole(std::uint32_t t) const { return vertex[3 * t] == kNoVertex; }
  Vec3 pos(std::uint32_t v) const {
    if (nodes) {
      const GraphNode& g = nodes[node[v].value];
      return {g.x, g.y, g.z};
    }
    return position[v];
  }

  /// The corner at the same vertex in the next triangle across the edge (v, vertex[next(c)]),
  /// or kNoCorner at a boundary.
  std::uint32_t swing(std::uint32_t c) const {
    const std::uint32_t o = opposite[prev(c)];
    return o == kNoCorner ? kNoCorner : prev(o);
  }
  /// The other way round: across the edge (v, vertex[prev(c)]).
  std::uint32_t swing_back(std::uint32_t c) const {
    const std::uint32_t o = opposite[next(c)];
    return o == kNoCorner ? kNoCorner : next(o);
  }
  Vec3 triangle_normal(std::uint32_t t) const;  // not normalised (twice the area)
  /// Calls f(t) for each triangle t around vertex u (swinging both ways from a boundary).
  template <class F>
  void for_each_triangle_at(std::uint32_t u, F&& f) const {
    const std::uint32_t start = vertex_corner[u];
    if (start == kNoCorner) return;
    std::uint32_t c = start;
    do {
      f(c / 3);
      c = swing(c);
    } while (c != kNoCorner && c != start);
    if (c == start) return;
    for (c = swing_back(start); c != kNoCorner && c != start; c = swing_back(c)) f(c / 3);
  }
};

/// Renumbers vertices along a Morton curve of their positions and triangles by their smallest
/// vertex, so that neighbours sit close in memory (the replay creates vertices and triangles
/// in merge order, which scatters them), and drops the holes. The new arrays are reserved for
/// `vertex_capacity` vertices and `triangle_capacity` triangles. Returns, per vertex i > 0,
/// the Morton level at which it starts a new cell (cells of side 2^(level - 1) grid units; 0:
/// the same code as vertex i - 1), for morton_cells.
std::vector<std::uint8_t> reorder_spatially(CornerMesh& m, std::size_t vertex_capacity = 0, std::size_t triangle_capacity = 0);

/// Morton cells of the mesh reorder_spatially left, from the levels it returned: each cell
/// is a contiguous range of vertices. Returns, for `levels` nested levels (each 8 times
/// coarser than the one before), the first vertex of every cell and, last, the vertex count;
/// the finest level has about `cell_vertices` vertices per cell (at least 1 cell).
std::vector<std::vector<std::uint32_t>> morton_cells(const std::vector<std::uint8_t>& cell_levels,
                                                     std::uint32_t cell_vertices, int levels);

/// Rings around marked vertices: `level` is 1 at the seeds and 0 elsewhere; afterwards a
/// vertex k rings from the nearest seed (k <= rings) has k + 1 (in parallel).
void mark_rings(const CornerMesh& m, std::vector<std::uint8_t>& level, int rings);

/// Drops the holes of `m` and the vertices no triangle uses, keeping the order of the rest:
/// renumbers the vertices' per-vertex arrays `per_vertex` alongside, and the vertex and
/// triangle numbers held in `vertex_refs` and `triangle_refs` (kNoVertex stays; a dropped
/// one becomes kNoVertex). Every vertex's corner is one of its triangles' after it.
void compact_corner_mesh(CornerMesh& m, std::initializer_list<std::vector<std::uint32_t>*> per_vertex,
                         std::vector<std::uint32_t>& vertex_refs, std::vector<std::uint32_t>& triangle_refs);

/// Builds the corner table of a consistently oriented mesh (node 0 for every vertex); edges with more than two
/// triangles or with clashing orientation are left unlinked (treated as boundaries).
CornerMesh build_corner_mesh(const Mesh& mesh);

}  // namespace crust::replay
