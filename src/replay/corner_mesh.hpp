// Internal: the mesh during the replay, as a corner table in flat arrays (about 64 bytes per
// vertex): for corner c of triangle c / 3, vertex[c] and opposite[c], the corner across the
// edge facing c (kNone on a boundary); one corner per vertex; positions as float32 relative
// to an origin. Triangles keep the orientation they were given.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "crust/types.hpp"

namespace crust::replay {

inline constexpr std::uint32_t kNoCorner = 0xffffffffu;

struct Float3 {
  float x, y, z;
};

struct CornerMesh {
  std::vector<Float3> position;            // per vertex
  std::vector<std::uint32_t> node;         // per vertex: the merge graph node it stands for
  std::vector<std::uint32_t> vertex_corner;  // per vertex: one of its corners
  std::vector<std::uint32_t> vertex;       // per corner
  std::vector<std::uint32_t> opposite;     // per corner

  static std::uint32_t next(std::uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
  static std::uint32_t prev(std::uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }
  std::size_t triangles() const { return vertex.size() / 3; }
  Vec3 pos(std::uint32_t v) const { return {position[v].x, position[v].y, position[v].z}; }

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
  /// The corners of vertex v, in swing order (a boundary vertex: from one boundary edge to
  /// the other).
  void star(std::uint32_t v, std::vector<std::uint32_t>& out) const;
  Vec3 triangle_normal(std::uint32_t t) const;  // not normalised (twice the area)
};

/// Renumbers vertices along a Morton curve of their positions and triangles by their first
/// vertex, so that neighbours sit close in memory (the replay appends vertices and triangles
/// in creation order, which scatters them). Capacities are not kept: reserve again.
void reorder_spatially(CornerMesh& m);

/// Builds the corner table of a consistently oriented mesh; edges with more than two
/// triangles or with clashing orientation are left unlinked (treated as boundaries).
CornerMesh build_corner_mesh(const Mesh& mesh);

}  // namespace crust::replay
