// The streamed inspection (see streamed_inspect.hpp). The conventions are inspect_mesh's and
// analyze_topology's (mesh_topology.cpp, inspect.cpp), computed from sorted streams:
// - half-edges sorted by (smaller key, larger key): one group per undirected edge;
// - corners sorted by vertex key: a vertex's corners are joined when their triangles share
//   an edge through it, that is, when they share a neighbouring key; more than one fan makes
//   it non-manifold;
// - components: faces joined across every edge; orientation: a union-find with parity over
//   the edges with exactly two triangles (the in-memory breadth-first search crosses only
//   those), a conflicting edge marks its component not orientable.
#include "crust/mesh/streamed_inspect.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <span>
#include <unordered_map>
#include <vector>

#include "crust/util/error.hpp"
#include "crust/util/external_sort.hpp"
#include "mesh/surface_distance.hpp"
#include "mesh/component_summary.hpp"
#include "mesh/parity_union_find.hpp"
#include "mesh/union_find.hpp"

namespace crust {

namespace {

constexpr std::size_t kLoopsKept = 10;

struct HalfEdgeRecord {
  std::uint64_t lo, hi;
  std::uint32_t face, forward;
  bool operator<(const HalfEdgeRecord& o) const {
    return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : face < o.face;
  }
};

struct CornerRecord {
  std::uint64_t v, a, b;  // the vertex and its two neighbours in the triangle
  std::uint32_t face, degenerate;
  bool operator<(const CornerRecord& o) const { return v != o.v ? v < o.v : face < o.face; }
};

struct TripleRecord {
  std::uint64_t k[3];
  bool operator<(const TripleRecord& o) const { return std::lexicographical_compare(k, k + 3, o.k, o.k + 3); }
  bool operator==(const TripleRecord& o) const { return std::equal(k, k + 3, o.k); }
};

struct KeyRecord {
  std::array<std::int64_t, 3> p;
  std::uint32_t input;  // 1: an input point, 0: a vertex
  std::uint32_t pad = 0;
  bool operator<(const KeyRecord& o) const { return p != o.p ? p < o.p : input < o.input; }
};

struct ComponentCounts {
  std::size_t triangles = 0, vertices = 0, edges = 0;
  std::uint32_t first_face = kNone;
  bool boundary = false, nonmanifold = false, conflict = false;
};

}  // namespace

std::array<std::int64_t, 3> position_key(const Vec3& p, double step) {
  if (step > 0) return {std::llround(p.x / step), std::llround(p.y / step), std::llround(p.z / step)};
  return {std::bit_cast<std::int64_t>(p.x + 0.0), std::bit_cast<std::int64_t>(p.y + 0.0), std::bit_cast<std::int64_t>(p.z + 0.0)};
}

struct StreamedInspector::Impl {
  Impl(const std::filesystem::path& scratch, std::size_t memory, const InspectOptions& o, std::uint64_t vertex_count,
       std::uint64_t expected_triangles)
      : options(o), file_vertices(vertex_count), batch_faces(std::max<std::size_t>(65536, memory / 4 / 400)),
        edges(scratch, "edges", memory / 4), corners(scratch, "corners", memory / 4),
        triples(scratch, "triples", memory / 8), keys(scratch, "keys", memory / 8),
        faces(static_cast<std::size_t>(std::min<std::uint64_t>(expected_triangles, 0x7fffffff))), rng(o.seed),
        reservoir_size(std::max<std::size_t>(o.samples, 65536)) {
    if (o.reference_mesh || o.reference_points) prepare_reference();
  }

  const InspectOptions& options;
  std::uint64_t file_vertices;
  std::size_t batch_faces;
  ExternalSorter<HalfEdgeRecord> edges;
  ExternalSorter<CornerRecord> corners;
  ExternalSorter<TripleRecord> triples;
  ExternalSorter<KeyRecord> keys;
  bool matching_inputs = false;
  ParityUnionFind faces;
  std::uint64_t triangles = 0, degenerate = 0;
  // Distances: a uniform reservoir of triangles, and the reference's samples with their
  // distance to the mesh so far (batches of triangles in an AABB tree each).
  std::mt19937_64 rng;
  std::size_t reservoir_size;
  std::vector<std::array<Vec3, 3>> reservoir;
  std::vector<std::array<Vec3, 3>> batch;
  Bounds reference_bounds;
  std::vector<Vec3> reference_samples;  // absolute
  std::vector<double> to_mesh;          // per reference sample

  void prepare_reference() {
    if (options.reference_mesh) {
      const Mesh& ref = *options.reference_mesh;
      for (const Triangle& t : ref.triangles)
        for (const PointId v : t) reference_bounds.extend(ref.origin + ref.vertices[v]);
      reference_samples = sample_surface(ref, options.samples, options.seed + 1);
      if (reference_samples.empty()) throw geometry_error("inspect: the reference mesh has no triangle of positive area");
    } else {
      for (const Vec3& p : *options.reference_points) reference_bounds.extend(p);
      reference_samples = *options.reference_points;
      reference_samples = subsample_points(reference_samples, options.samples, options.seed + 1);  // as surface_distances
    }
    if (!(reference_bounds.diagonal() > 0))
      throw geometry_error("inspect: the reference has an empty or zero-size bounding box");
    to_mesh.assign(reference_samples.size(), std::numeric_limits<double>::infinity());
  }

  void add(const std::array<std::uint64_t, 3>& k, const std::array<Vec3, 3>& p, double step) {
    if (triangles >= std::uint64_t{0x7fffffff}) throw resource_error("inspect: more than 2^31 triangles");
    const auto f = static_cast<std::uint32_t>(triangles++);
    if (faces.size() <= f) faces.grow(std::max<std::size_t>(1024, 2 * faces.size()));
    const bool degen = k[0] == k[1] || k[1] == k[2] || k[0] == k[2];
    for (int i = 0; i < 3; ++i) {
      corners.add({k[i], k[(i + 1) % 3], k[(i + 2) % 3], f, degen ? 1u : 0u});
      if (matching_inputs) keys.add({position_key(p[i], step), 0});
    }
    if (degen) {
      ++degenerate;
      return;
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t a = k[i], b = k[(i + 1) % 3];
      edges.add({std::min(a, b), std::max(a, b), f, a < b ? 1u : 0u});
    }
    TripleRecord t{{k[0], k[1], k[2]}};
    std::sort(t.k, t.k + 3);
    triples.add(t);
    if (!to_mesh.empty()) {
      if (reservoir.size() < reservoir_size) {
        reservoir.push_back(p);
      } else if (const std::uint64_t j = rng() % (triangles); j < reservoir_size) {
        reservoir[j] = p;
      }
      batch.push_back(p);
      if (batch.size() >= batch_faces) flush_batch();
    }
  }

  void flush_batch() {
    if (batch.empty()) return;
    Mesh m;
    m.origin = reference_bounds.centre();
    for (const auto& t : batch) {
      const auto base = static_cast<PointId>(m.vertices.size());
      for (const Vec3& q : t) m.vertices.push_back(q - m.origin);
      m.triangles.push_back({base, base + 1, base + 2});
    }
    batch.clear();
    const std::vector<double> d = distances_to_mesh(m, reference_samples);
    for (std::size_t i = 0; i < d.size(); ++i) to_mesh[i] = std::min(to_mesh[i], d[i]);
  }

  /// What the first pass over the edges finds besides the counts.
  struct EdgeFindings {
    std::vector<std::pair<std::uint64_t, std::uint64_t>> boundary;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> nonmanifold_joins;  // faces across >2-face edges
    std::vector<std::uint32_t> conflicts;                                     // a face of each conflicting edge
  };
  std::unordered_map<std::uint32_t, ComponentCounts> by_root;
  SparseUnionFind joined;

  std::uint32_t component_root(std::uint32_t f) { return joined.find(faces.find(f).first); }

  /// Edges: counts, boundary edges, components and orientation.
  EdgeFindings scan_edges(Topology& topo) {
    EdgeFindings out;
    for_each_edge([&](std::span<const HalfEdgeRecord> e) {
      ++topo.edges;
      if (e.size() == 1) {
        ++topo.boundary_edges;
        out.boundary.emplace_back(e[0].lo, e[0].hi);
      } else if (e.size() > 2) {
        ++topo.nonmanifold_edges;
        for (const HalfEdgeRecord& x : e.subspan(1)) out.nonmanifold_joins.emplace_back(e[0].face, x.face);
      } else {
        const bool same = e[0].forward == e[1].forward;
        if (same) ++topo.inconsistent_edges;
        if (!faces.unite(e[0].face, e[1].face, same)) out.conflicts.push_back(e[0].face);
      }
    });
    for (const auto& [a, b] : out.nonmanifold_joins) joined.unite(faces.find(a).first, faces.find(b).first);
    return out;
  }

  /// One vertex's corners: its fans (corners joined through a shared neighbour), and the
  /// faces and vertices per component. Returns whether it has more than one fan.
  bool vertex_corners(const std::vector<CornerRecord>& group) {
    std::vector<std::size_t> live;
    for (std::size_t i = 0; i < group.size(); ++i)
      if (!group[i].degenerate) live.push_back(i);
    if (live.empty()) return false;
    UnionFind fans(live.size());
    std::vector<std::pair<std::uint64_t, std::uint32_t>> neighbours;  // (neighbour key, corner)
    for (std::uint32_t i = 0; i < live.size(); ++i) {
      neighbours.emplace_back(group[live[i]].a, i);
      neighbours.emplace_back(group[live[i]].b, i);
    }
    std::sort(neighbours.begin(), neighbours.end());
    for (std::size_t i = 1; i < neighbours.size(); ++i)
      if (neighbours[i].first == neighbours[i - 1].first) fans.unite(neighbours[i].second, neighbours[i - 1].second);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> fan_components;  // (component root, fan root)
    for (std::uint32_t i = 0; i < live.size(); ++i) {
      const CornerRecord& c = group[live[i]];
      const std::uint32_t root = component_root(c.face);
      ComponentCounts& k = by_root[root];
      ++k.triangles;  // three corners per triangle: divided later
      k.first_face = std::min(k.first_face, c.face);
      if (fans.is_root(i)) fan_components.emplace_back(root, i);
    }
    std::sort(fan_components.begin(), fan_components.end());
    for (std::size_t i = 0; i < fan_components.size(); ++i) {
      ComponentCounts& k = by_root[fan_components[i].first];
      if (i > 0 && fan_components[i].first == fan_components[i - 1].first) k.nonmanifold = true;
      else ++k.vertices;
    }
    return fan_components.size() > 1;
  }

  /// Corners by vertex: referenced vertices, non-manifold ones, per component.
  void scan_corners(Topology& topo) {
    std::vector<CornerRecord> group;
    const auto done = [&] {
      ++topo.referenced_vertices;
      topo.nonmanifold_vertices += vertex_corners(group) ? 1 : 0;
      group.clear();
    };
    corners.for_each([&](const CornerRecord& c) {
      if (!group.empty() && group.front().v != c.v) done();
      group.push_back(c);
    });
    if (!group.empty()) done();
  }

  /// Per component: the edges of the second pass, then the summaries by decreasing size.
  std::vector<ComponentSummary> summarize_components(const EdgeFindings& found) {
    for_each_edge([&](std::span<const HalfEdgeRecord> e) {
      ComponentCounts& k = by_root[component_root(e[0].face)];
      ++k.edges;
      k.boundary |= e.size() == 1;
      k.nonmanifold |= e.size() > 2;
    });
    for (const std::uint32_t f : found.conflicts) by_root[component_root(f)].conflict = true;
    std::vector<ComponentCounts> components;
    for (auto& [root, k] : by_root) {
      k.triangles /= 3;
      components.push_back(k);
    }
    std::sort(components.begin(), components.end(), [](const ComponentCounts& a, const ComponentCounts& b) {
      return a.triangles != b.triangles ? a.triangles > b.triangles : a.first_face < b.first_face;
    });
    std::vector<ComponentSummary> out;
    for (const ComponentCounts& k : components)
      out.push_back(detail::component_summary(k.triangles, k.vertices, k.edges, k.boundary, k.nonmanifold, k.conflict));
    return out;
  }

  std::size_t count_duplicates() {
    std::size_t duplicates = 0;
    bool have_last = false;
    TripleRecord last{};
    triples.for_each([&](const TripleRecord& t) {
      if (have_last && t == last) ++duplicates;
      last = t, have_last = true;
    });
    return duplicates;
  }

  /// Components of the boundary-edge graph, and the largest ones' sizes in edges.
  static std::size_t boundary_loops(const EdgeFindings& found, std::vector<std::size_t>& largest) {
    std::unordered_map<std::uint64_t, std::uint32_t> vertex;
    for (const auto& [a, b] : found.boundary)
      for (const std::uint64_t v : {a, b}) vertex.emplace(v, static_cast<std::uint32_t>(vertex.size()));
    UnionFind loops(vertex.size());
    std::size_t merges = 0;
    for (const auto& [a, b] : found.boundary) merges += loops.unite(vertex[a], vertex[b]);
    std::unordered_map<std::uint32_t, std::size_t> edges;
    for (const auto& [a, b] : found.boundary) ++edges[loops.find(vertex[a])];
    for (const auto& [root, n] : edges) largest.push_back(n);
    std::sort(largest.begin(), largest.end(), std::greater<>());
    if (largest.size() > kLoopsKept) largest.resize(kLoopsKept);
    return vertex.size() - merges;
  }

  Inspection finish() {
    Inspection out;
    Topology& topo = out.topology;
    topo.triangles = triangles;
    topo.degenerate_triangles = degenerate;
    faces.grow(std::max<std::size_t>(faces.size(), triangles));
    const EdgeFindings found = scan_edges(topo);
    scan_corners(topo);
    topo.vertices = file_vertices > 0 ? file_vertices : topo.referenced_vertices;
    out.components = summarize_components(found);
    topo.components = out.components.size();
    topo.duplicate_triangles = count_duplicates();
    topo.boundary_loops = boundary_loops(found, out.largest_loops);
    topo.euler_characteristic = static_cast<std::int64_t>(topo.referenced_vertices) -
                                static_cast<std::int64_t>(topo.edges) +
                                static_cast<std::int64_t>(topo.triangles - topo.degenerate_triangles);
    if (matching_inputs) out.used_input_fraction = input_fraction();
    if (!to_mesh.empty()) out.distances = distances();
    return out;
  }

  template <class Visit>
  void for_each_edge(const Visit& visit) {
    std::vector<HalfEdgeRecord> group;
    edges.for_each([&](const HalfEdgeRecord& h) {
      if (!group.empty() && (group.front().lo != h.lo || group.front().hi != h.hi)) {
        visit(std::span<const HalfEdgeRecord>(group));
        group.clear();
      }
      group.push_back(h);
    });
    if (!group.empty()) visit(std::span<const HalfEdgeRecord>(group));
  }

  /// The fraction of the input points whose key is a vertex's.
  double input_fraction() {
    std::uint64_t inputs = 0, used = 0;
    bool vertex_here = false, have = false;
    std::array<std::int64_t, 3> at{};
    keys.for_each([&](const KeyRecord& k) {
      if (!have || k.p != at) at = k.p, have = true, vertex_here = false;
      if (k.input == 0) {
        vertex_here = true;
      } else {
        ++inputs;
        used += vertex_here ? 1 : 0;
      }
    });
    return inputs ? static_cast<double>(used) / static_cast<double>(inputs) : 0.0;
  }

  DistanceSummary distances() {
    flush_batch();
    if (reservoir.empty()) throw geometry_error("inspect: the mesh has no triangle of positive area to sample");
    Mesh sampled;
    for (const auto& t : reservoir) {
      const auto base = static_cast<PointId>(sampled.vertices.size());
      for (const Vec3& q : t) sampled.vertices.push_back(q);
      sampled.triangles.push_back({base, base + 1, base + 2});
    }
    const std::vector<Vec3> mesh_samples = sample_surface(sampled, options.samples, options.seed);
    if (mesh_samples.empty()) throw geometry_error("inspect: the mesh has no triangle of positive area to sample");
    const std::vector<double> to_reference =
        options.reference_mesh ? distances_to_mesh(*options.reference_mesh, mesh_samples)
                               : distances_to_point_set(*options.reference_points, mesh_samples);
    return combine_distances(to_reference, to_mesh, reference_bounds.diagonal());
  }
};

StreamedInspector::StreamedInspector(const std::filesystem::path& scratch, std::size_t memory_bytes,
                                     const InspectOptions& options, std::uint64_t vertices, std::uint64_t triangles)
    : impl_(std::make_unique<Impl>(scratch, memory_bytes, options, vertices, triangles)) {}

StreamedInspector::~StreamedInspector() = default;

void StreamedInspector::add(const std::array<std::uint64_t, 3>& keys, const std::array<Vec3, 3>& positions) {
  impl_->add(keys, positions, impl_->options.input_tolerance);
}

void StreamedInspector::add_input_point(const std::array<std::int64_t, 3>& key) {
  impl_->keys.add({key, 1});
}

void StreamedInspector::match_inputs() { impl_->matching_inputs = true; }

Inspection StreamedInspector::finish() { return impl_->finish(); }

}  // namespace crust
