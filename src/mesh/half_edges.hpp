// Directed edges of a mesh's non-degenerate triangles, sorted by their undirected vertex
// pair: the basis of the topology analysis and of the inspection.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::detail {

/// One directed edge of a triangle, keyed by its undirected vertex pair.
struct HalfEdge {
  std::uint64_t key;  // (min << 32) | max of the two vertex ids
  FaceId face;
  std::uint8_t slot;  // runs from corner `slot` to corner `slot + 1` of `face`
  bool forward;       // runs from the smaller to the larger vertex id
  /// Corner id (3 * face + slot) at the smaller (`low`) or larger end of the edge.
  std::uint32_t corner(bool low) const { return 3 * face + ((forward == low) ? slot : (slot + 1) % 3); }
};

inline std::vector<HalfEdge> sorted_half_edges(const std::vector<Triangle>& triangles) {
  std::vector<HalfEdge> h;
  h.reserve(3 * triangles.size());
  for (FaceId f = 0; f < triangles.size(); ++f) {
    const Triangle& t = triangles[f];
    if (is_degenerate(t)) continue;
    for (std::uint8_t s = 0; s < 3; ++s) {
      const std::uint64_t a = t[s], b = t[(s + 1) % 3];
      h.push_back({(std::min(a, b) << 32) | std::max(a, b), f, s, a < b});
    }
  }
  std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key; });
  return h;
}

inline std::vector<HalfEdge> sorted_half_edges(const Mesh& mesh) { return sorted_half_edges(mesh.triangles); }

}  // namespace crust::detail
