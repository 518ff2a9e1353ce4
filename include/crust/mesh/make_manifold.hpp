// The last check before any output is written (issue 37): every edge on at most two
// triangles, every vertex on one fan of triangles.
#pragma once

#include <cstddef>

#include "crust/util/types.hpp"

namespace crust {

struct ManifoldRepair {
  std::size_t nonmanifold_edges = 0;   // edges found on three or more triangles
  std::size_t triangles_removed = 0;   // beyond the two kept on each of them
  std::size_t pinched_vertices = 0;    // vertices found on two or more fans
  std::size_t vertices_split = 0;      // the copies made of them, one per fan but the largest
  template <class F>
  void each(F&& f) const {
    f("nonmanifold_edges", nonmanifold_edges), f("triangles_removed", triangles_removed);
    f("pinched_vertices", pinched_vertices), f("vertices_split", vertices_split);
  }
};

/// On an edge of three or more triangles, keeps the first (in triangle order) and the first
/// after it that runs the edge the other way (else the second), and removes the others;
/// then gives every fan of a pinched vertex but its largest a copy of the vertex (the same
/// position and input index, so the vertex is still its input point). The result has no
/// non-manifold edge or vertex; a mesh that had none comes back unchanged.
ManifoldRepair make_manifold(Mesh& mesh);

}  // namespace crust
