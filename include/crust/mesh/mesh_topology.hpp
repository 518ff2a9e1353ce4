// Topology of a triangle mesh: what a user (and every test) wants to know about a result.
#pragma once

#include <cstddef>
#include <cstdint>

#include "crust/util/types.hpp"

namespace crust {

struct Topology {
  std::size_t vertices = 0;              // all vertices of the mesh
  std::size_t referenced_vertices = 0;   // vertices used by at least one triangle
  std::size_t triangles = 0;
  std::size_t edges = 0;                 // distinct undirected edges
  std::size_t boundary_edges = 0;        // edges with exactly one triangle
  std::size_t nonmanifold_edges = 0;     // edges with more than two triangles
  std::size_t nonmanifold_vertices = 0;  // vertices whose triangles form more than one fan
  std::size_t inconsistent_edges = 0;    // manifold edges whose two triangles traverse it in the same direction
  std::size_t degenerate_triangles = 0;  // triangles with a repeated vertex index
  std::size_t duplicate_triangles = 0;   // triangles with the same vertex set as an earlier one
  std::size_t boundary_loops = 0;        // closed loops of boundary edges
  std::size_t components = 0;            // edge-connected components of triangles
  std::int64_t euler_characteristic = 0; // V - E + F over referenced vertices

  bool is_closed_manifold() const {
    return boundary_edges == 0 && nonmanifold_edges == 0 && nonmanifold_vertices == 0 &&
           degenerate_triangles == 0 && duplicate_triangles == 0;
  }
  bool is_consistently_oriented() const { return inconsistent_edges == 0; }
  /// Genus of a single closed orientable component: (2 - chi) / 2; -1 when not applicable.
  int genus() const {
    if (!is_closed_manifold() || components != 1) return -1;
    return static_cast<int>((2 - euler_characteristic) / 2);
  }
};

Topology analyze_topology(const Mesh& mesh);

/// Signed volume enclosed by the triangles (positive for outward-oriented closed meshes).
double signed_volume(const Mesh& mesh);

}  // namespace crust
