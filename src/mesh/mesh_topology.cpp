// Topology of a triangle mesh from one sorted list of half-edges (no per-edge map).
//
// Conventions behind the counts of crust::Topology:
// - A degenerate triangle (a repeated index) counts in `triangles` and
//   `degenerate_triangles` and is otherwise ignored: it adds no edge, no face to the
//   Euler characteristic, joins no component and belongs to no fan. Its vertices still
//   count as referenced (the header's "used by at least one triangle").
// - euler_characteristic = referenced_vertices - edges + (triangles - degenerate_triangles).
// - duplicate_triangles: among non-degenerate triangles, those whose vertex set (orientation
//   ignored) equals the set of another one, once per extra copy. The copies' edges count
//   as usual, so a duplicated face of a closed mesh also shows as nonmanifold edges.
// - nonmanifold_vertices: the corners of a vertex are joined when their triangles share an
//   edge through the vertex; a vertex with more than one resulting fan is nonmanifold.
//   (Triangles around a nonmanifold edge join the fans of its two ends.)
// - boundary_loops: connected components of the graph of boundary edges. Two loops that
//   touch at a vertex (a vertex with four boundary edges) therefore count as one loop.
// - components: triangles joined through shared edges (any number of triangles per edge).
#include "crust/mesh/mesh_topology.hpp"

#include <algorithm>
#include <span>
#include <string>
#include <utility>

#include "crust/util/error.hpp"
#include "mesh/half_edges.hpp"
#include "mesh/union_find.hpp"

namespace crust {
namespace {

using detail::HalfEdge;
using detail::sorted_half_edges;


using BoundaryEdges = std::vector<std::pair<PointId, PointId>>;


void check_mesh(const Mesh& mesh, const char* caller) {
  if (mesh.triangles.size() > kNone / 3)
    throw resource_error(std::string(caller) + ": too many triangles for 32-bit corner ids");
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (const PointId v : mesh.triangles[f])
      if (v >= mesh.vertices.size())
        throw geometry_error(std::string(caller) + ": triangle " + std::to_string(f) +
                             " references vertex " + std::to_string(v) + " but the mesh has " +
                             std::to_string(mesh.vertices.size()) + " vertices");
}


/// Corner ids (3 * face + slot) of the smaller and the larger vertex of a half-edge.

struct EdgeScan {
  Topology& topo;
  UnionFind faces;
  UnionFind corners;
  BoundaryEdges boundary;
};

/// Counts one undirected edge (all its half-edges) and joins its faces and corners.
void classify_edge(std::span<const HalfEdge> group, EdgeScan& scan) {
  ++scan.topo.edges;
  if (group.size() == 1) {
    ++scan.topo.boundary_edges;
    scan.boundary.emplace_back(static_cast<PointId>(group[0].key >> 32),
                               static_cast<PointId>(group[0].key & 0xffffffffu));
  } else if (group.size() > 2) {
    ++scan.topo.nonmanifold_edges;
  } else if (group[0].forward == group[1].forward) {
    ++scan.topo.inconsistent_edges;
  }
  for (std::size_t k = 1; k < group.size(); ++k) {
    scan.faces.unite(group[0].face, group[k].face);
    scan.corners.unite(group[0].corner(true), group[k].corner(true));
    scan.corners.unite(group[0].corner(false), group[k].corner(false));
  }
}

void scan_edges(const std::vector<HalfEdge>& h, EdgeScan& scan) {
  for (std::size_t i = 0; i < h.size();) {
    std::size_t j = i + 1;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    classify_edge(std::span<const HalfEdge>(h).subspan(i, j - i), scan);
    i = j;
  }
}

std::size_t count_referenced(const Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles)
    for (const PointId v : t) used[v] = true;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
}

std::size_t count_degenerate(const Mesh& mesh) {
  return static_cast<std::size_t>(
      std::count_if(mesh.triangles.begin(), mesh.triangles.end(), is_degenerate));
}

std::size_t count_duplicates(const Mesh& mesh) {
  std::vector<Triangle> sets;
  sets.reserve(mesh.triangles.size());
  for (Triangle t : mesh.triangles) {
    if (is_degenerate(t)) continue;
    std::sort(t.begin(), t.end());
    sets.push_back(t);
  }
  std::sort(sets.begin(), sets.end());
  std::size_t duplicates = 0;
  for (std::size_t i = 1; i < sets.size(); ++i) duplicates += sets[i] == sets[i - 1];
  return duplicates;
}

std::size_t count_components(const Mesh& mesh, const UnionFind& faces) {
  std::size_t n = 0;
  for (FaceId f = 0; f < mesh.triangles.size(); ++f)
    n += !is_degenerate(mesh.triangles[f]) && faces.is_root(f);
  return n;
}

/// Each root of the corner union-find is one fan of the vertex at that corner.
std::size_t count_nonmanifold_vertices(const Mesh& mesh, const UnionFind& corners) {
  std::vector<std::uint8_t> fans(mesh.vertices.size(), 0);
  for (FaceId f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    if (is_degenerate(t)) continue;
    for (std::uint32_t s = 0; s < 3; ++s)
      if (corners.is_root(3 * f + s) && fans[t[s]] < 2) ++fans[t[s]];
  }
  return static_cast<std::size_t>(std::count(fans.begin(), fans.end(), std::uint8_t{2}));
}

/// Components of the boundary-edge graph: its vertices minus the merges that joined them.
std::size_t count_boundary_loops(std::size_t vertices, const BoundaryEdges& boundary) {
  UnionFind loops(vertices);
  std::vector<bool> on_boundary(vertices, false);
  std::size_t boundary_vertices = 0, merges = 0;
  for (const auto& [a, b] : boundary) {
    for (const PointId v : {a, b}) {
      if (on_boundary[v]) continue;
      on_boundary[v] = true;
      ++boundary_vertices;
    }
    merges += loops.unite(a, b);
  }
  return boundary_vertices - merges;
}

}  // namespace

Topology analyze_topology(const Mesh& mesh) {
  check_mesh(mesh, "analyze_topology");
  Topology topo;
  topo.vertices = mesh.vertices.size();
  topo.triangles = mesh.triangles.size();
  topo.referenced_vertices = count_referenced(mesh);
  topo.degenerate_triangles = count_degenerate(mesh);
  topo.duplicate_triangles = count_duplicates(mesh);

  EdgeScan scan{topo, UnionFind(mesh.triangles.size()), UnionFind(3 * mesh.triangles.size()), {}};
  scan_edges(sorted_half_edges(mesh), scan);
  topo.components = count_components(mesh, scan.faces);
  topo.nonmanifold_vertices = count_nonmanifold_vertices(mesh, scan.corners);
  topo.boundary_loops = count_boundary_loops(mesh.vertices.size(), scan.boundary);

  const auto faces = static_cast<std::int64_t>(topo.triangles - topo.degenerate_triangles);
  topo.euler_characteristic = static_cast<std::int64_t>(topo.referenced_vertices) -
                              static_cast<std::int64_t>(topo.edges) + faces;
  return topo;
}

double signed_volume(const Mesh& mesh) {
  check_mesh(mesh, "signed_volume");
  double six_volume = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    six_volume += dot(a, cross(mesh.vertices[t[1]], mesh.vertices[t[2]]));
  }
  return six_volume / 6;
}

}  // namespace crust
