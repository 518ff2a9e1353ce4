// inspect_mesh: topology, boundary loops, per-component summaries, how many input points are
// vertices, and (with a reference) sampled distances.
//
// Conventions, on top of analyze_topology's (degenerate triangles belong to no component):
// - Components are triangles joined through shared edges, listed by size (descending).
// - A component is closed when none of its edges is a boundary edge. Its Euler
//   characteristic counts the vertices, edges and triangles it uses (a vertex shared by two
//   components counts in both). Its genus is (2 - euler) / 2 when it is closed, orientable
//   and manifold (no edge with more than two triangles, one fan around every vertex).
// - Orientable: the triangles can be oriented so that every edge with exactly two of them is
//   traversed once each way; tried by a breadth-first search over those edges.
#include "crust/mesh/inspect.hpp"

#include <algorithm>
#include <functional>
#include <numeric>
#include <span>

#include "mesh/component_summary.hpp"
#include "mesh/input_coverage.hpp"
#include "mesh/surface_distance.hpp"
#include "mesh/half_edges.hpp"
#include "mesh/union_find.hpp"

namespace crust {
namespace {

using detail::HalfEdge;
using detail::sorted_half_edges;

constexpr std::size_t kLoopsKept = 10;




/// Calls visit(group) with the half-edges of each undirected edge.
template <class Visit>
void for_each_edge(const std::vector<HalfEdge>& h, const Visit& visit) {
  for (std::size_t i = 0; i < h.size();) {
    std::size_t j = i + 1;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    visit(std::span<const HalfEdge>(h).subspan(i, j - i));
    i = j;
  }
}

/// Sizes (in edges) of the components of the boundary-edge graph, largest first.
std::vector<std::size_t> largest_loops(const Mesh& mesh, const std::vector<HalfEdge>& h) {
  UnionFind loops(mesh.vertices.size());
  std::vector<PointId> first_vertex;
  for_each_edge(h, [&](std::span<const HalfEdge> e) {
    if (e.size() != 1) return;
    const auto a = static_cast<PointId>(e[0].key >> 32), b = static_cast<PointId>(e[0].key & 0xffffffffu);
    loops.unite(a, b);
    first_vertex.push_back(a);
  });
  std::vector<std::size_t> edges(mesh.vertices.size(), 0);
  for (const PointId v : first_vertex) ++edges[loops.find(v)];
  std::vector<std::size_t> sizes;
  for (const std::size_t n : edges)
    if (n > 0) sizes.push_back(n);
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  if (sizes.size() > kLoopsKept) sizes.resize(kLoopsKept);
  return sizes;
}

/// What the per-component summary is made of.
struct ComponentCounts {
  std::size_t triangles = 0, vertices = 0, edges = 0;
  bool boundary = false, nonmanifold = false, conflict = false;
};

struct Components {
  std::vector<std::uint32_t> label;  // per face; kNone for degenerate faces
  std::vector<ComponentCounts> counts;
};

/// Edge-connected components, numbered by decreasing size (ties: first face first).
Components label_components(const Mesh& mesh, const std::vector<HalfEdge>& h) {
  UnionFind faces(mesh.triangles.size());
  for_each_edge(h, [&](std::span<const HalfEdge> e) {
    for (const HalfEdge& x : e.subspan(1)) faces.unite(e[0].face, x.face);
  });
  Components c;
  c.label.assign(mesh.triangles.size(), kNone);
  std::vector<std::uint32_t> root_label(mesh.triangles.size(), kNone), sizes;
  for (FaceId f = 0; f < mesh.triangles.size(); ++f) {
    if (is_degenerate(mesh.triangles[f])) continue;
    std::uint32_t& l = root_label[faces.find(f)];
    if (l == kNone) l = static_cast<std::uint32_t>(sizes.size()), sizes.push_back(0);
    ++sizes[c.label[f] = l];
  }
  std::vector<std::uint32_t> order(sizes.size()), rank(sizes.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return sizes[a] > sizes[b]; });
  for (std::uint32_t r = 0; r < order.size(); ++r) rank[order[r]] = r;
  for (std::uint32_t& l : c.label)
    if (l != kNone) l = rank[l];
  c.counts.resize(sizes.size());
  for (std::uint32_t r = 0; r < order.size(); ++r) c.counts[r].triangles = sizes[order[r]];
  return c;
}

/// Edges, boundary and nonmanifold edges per component; corners joined across edges.
void count_edges(const std::vector<HalfEdge>& h, Components& c, UnionFind& corners) {
  for_each_edge(h, [&](std::span<const HalfEdge> e) {
    ComponentCounts& k = c.counts[c.label[e[0].face]];
    ++k.edges;
    k.boundary |= e.size() == 1;
    k.nonmanifold |= e.size() > 2;
    for (const HalfEdge& x : e.subspan(1)) {
      corners.unite(e[0].corner(true), x.corner(true));
      corners.unite(e[0].corner(false), x.corner(false));
    }
  });
}

/// Vertices per component; a vertex with more than one fan in its component is nonmanifold.
void count_vertices(const Mesh& mesh, Components& c, const UnionFind& corners) {
  std::vector<std::uint64_t> fans;  // (component << 32) | vertex, once per fan
  for (FaceId f = 0; f < mesh.triangles.size(); ++f) {
    if (c.label[f] == kNone) continue;
    for (std::uint32_t s = 0; s < 3; ++s)
      if (corners.is_root(3 * f + s)) fans.push_back((std::uint64_t{c.label[f]} << 32) | mesh.triangles[f][s]);
  }
  std::sort(fans.begin(), fans.end());
  for (std::size_t i = 0; i < fans.size(); ++i) {
    ComponentCounts& k = c.counts[fans[i] >> 32];
    if (i > 0 && fans[i] == fans[i - 1]) k.nonmanifold = true;
    else ++k.vertices;
  }
}

/// Across each slot's edge (when it has exactly two triangles): the other face, and whether
/// both traverse it the same way (then one of them must flip).
struct Link {
  FaceId face = kNone;
  bool same = false;
};

std::vector<Link> manifold_links(std::size_t faces, const std::vector<HalfEdge>& h) {
  std::vector<Link> links(3 * faces);
  for_each_edge(h, [&](std::span<const HalfEdge> e) {
    if (e.size() != 2) return;
    const bool same = e[0].forward == e[1].forward;
    links[3 * e[0].face + e[0].slot] = {e[1].face, same};
    links[3 * e[1].face + e[1].slot] = {e[0].face, same};
  });
  return links;
}

/// Breadth-first orientation of each component; a face reached with both orientations
/// marks its component as non-orientable.
void find_orientation_conflicts(const Mesh& mesh, const std::vector<HalfEdge>& h, Components& c) {
  const std::vector<Link> links = manifold_links(mesh.triangles.size(), h);
  std::vector<std::int8_t> flip(mesh.triangles.size(), -1);
  std::vector<FaceId> queue;
  for (FaceId start = 0; start < mesh.triangles.size(); ++start) {
    if (c.label[start] == kNone || flip[start] >= 0) continue;
    flip[start] = 0;
    queue.assign(1, start);
    while (!queue.empty()) {
      const FaceId f = queue.back();
      queue.pop_back();
      for (std::uint32_t s = 0; s < 3; ++s) {
        const Link& l = links[3 * f + s];
        if (l.face == kNone) continue;
        const auto want = static_cast<std::int8_t>(flip[f] ^ l.same);
        if (flip[l.face] < 0) flip[l.face] = want, queue.push_back(l.face);
        else if (flip[l.face] != want) c.counts[c.label[f]].conflict = true;
      }
    }
  }
}

ComponentSummary summarize(const ComponentCounts& k) {
  return detail::component_summary(k.triangles, k.vertices, k.edges, k.boundary, k.nonmanifold, k.conflict);
}

std::vector<ComponentSummary> component_summaries(const Mesh& mesh, const std::vector<HalfEdge>& h) {
  Components c = label_components(mesh, h);
  UnionFind corners(3 * mesh.triangles.size());
  count_edges(h, c, corners);
  count_vertices(mesh, c, corners);
  find_orientation_conflicts(mesh, h, c);
  std::vector<ComponentSummary> out;
  out.reserve(c.counts.size());
  for (const ComponentCounts& k : c.counts) out.push_back(summarize(k));
  return out;
}

}  // namespace

Inspection inspect_mesh(const Mesh& mesh, const InspectOptions& options) {
  Inspection result;
  result.topology = analyze_topology(mesh);  // also checks the vertex indices
  const std::vector<HalfEdge> h = sorted_half_edges(mesh);
  result.largest_loops = largest_loops(mesh, h);
  result.components = component_summaries(mesh, h);
  if (options.input_points)
    result.used_input_fraction = used_input_fraction(mesh, *options.input_points, options.input_tolerance);
  if (options.reference_mesh || options.reference_points) {
    result.distances = surface_distances(mesh, options.reference_mesh,
                                         options.reference_mesh ? nullptr : options.reference_points,
                                         options.samples, options.seed);
  }
  return result;
}

}  // namespace crust
