#include "replay/corner_mesh.hpp"

#include <algorithm>
#include <atomic>
#include <array>
#include <bit>
#include <numeric>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "crust/util/morton.hpp"

namespace crust::replay {

Vec3 CornerMesh::triangle_normal(std::uint32_t t) const {
  const Vec3 a = pos(vertex[3 * t]), b = pos(vertex[3 * t + 1]), c = pos(vertex[3 * t + 2]);
  return cross(b - a, c - a);
}

namespace {

Bounds vertex_bounds(const CornerMesh& m) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(m.vertices())), Bounds{},
      [&](const auto& r, Bounds b) {
        for (std::uint32_t v = r.begin(); v < r.end(); ++v) {
          if (m.node[v] != kNoNode) b.extend(m.pos(v));
        }
        return b;
      },
      [](Bounds a, const Bounds& b) {
        if (!b.empty()) a.extend(b.min), a.extend(b.max);
        return a;
      });
}

/// Vertices by Morton code, holes (node kNoNode) left out: `new_vertex` maps the old numbers
/// (kNoVertex for holes). Returns each new vertex's cell level against its predecessor.
std::vector<std::uint8_t> reorder_vertices(CornerMesh& m, std::size_t vertex_capacity,
                                           std::vector<std::uint32_t>& new_vertex) {
  const auto nv = static_cast<std::uint32_t>(m.vertices());
  new_vertex.assign(nv, kNoVertex);
  std::vector<std::uint8_t> cell_level;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key;
  key.reserve(nv);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (m.node[v] != kNoNode) key.push_back({0, v});
  }
  const Bounds b = vertex_bounds(m);
  tbb::parallel_for(std::size_t{0}, key.size(), [&](std::size_t i) { key[i].first = morton_code(m.pos(key[i].second), b); });
  tbb::parallel_sort(key.begin(), key.end());
  const auto live = static_cast<std::uint32_t>(key.size());
  cell_level.resize(live);
  tbb::parallel_for(std::uint32_t{1}, std::max<std::uint32_t>(live, 1), [&](std::uint32_t i) {
    const std::uint64_t x = key[i - 1].first ^ key[i].first;
    cell_level[i] = x == 0 ? 0 : static_cast<std::uint8_t>((63 - std::countl_zero(x)) / 3 + 1);
  });
  std::vector<Vec3> position;
  std::vector<CompactNodeId> node;
  node.reserve(std::max<std::size_t>(vertex_capacity, live));
  node.resize(live);
  if (!m.nodes) position.resize(live);
  tbb::parallel_for(std::uint32_t{0}, live, [&](std::uint32_t i) {
    const std::uint32_t v = key[i].second;
    new_vertex[v] = i;
    node[i] = m.node[v];
    if (!m.nodes) position[i] = m.position[v];
  });
  m.position = std::move(position);
  m.node = std::move(node);
  return cell_level;
}

}  // namespace

std::vector<std::uint8_t> reorder_spatially(CornerMesh& m, std::size_t vertex_capacity, std::size_t triangle_capacity) {
  const auto nv = static_cast<std::uint32_t>(m.vertices());
  const auto nt = static_cast<std::uint32_t>(m.triangles());
  std::vector<std::uint32_t> new_vertex;
  std::vector<std::uint8_t> cell_level = reorder_vertices(m, vertex_capacity, new_vertex);
  // Triangles by their smallest (new) vertex, a counting sort; holes (vertex kNoVertex) are
  // left out.
  std::vector<std::uint32_t> first(m.node.size() + 1, 0);  // then: where each vertex's triangles start
  tbb::parallel_for(std::uint32_t{0}, nt, [&](std::uint32_t t) {
    if (m.hole(t)) return;
    for (std::uint32_t k = 3 * t; k < 3 * t + 3; ++k) m.vertex[k] = new_vertex[m.vertex[k]];
  });
  new_vertex = {};
  const auto smallest = [&](std::uint32_t t) { return std::min({m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]}); };
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (!m.hole(t)) ++first[smallest(t) + 1];
  }
  for (std::size_t v = 1; v < first.size(); ++v) first[v] += first[v - 1];
  const std::uint32_t live = first.back();
  std::vector<std::uint32_t> new_triangle(nt, kNoVertex);
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (!m.hole(t)) new_triangle[t] = first[smallest(t)]++;
  }
  first = {};
  const auto corner = [&](std::uint32_t c) { return c == kNoCorner ? c : 3 * new_triangle[c / 3] + c % 3; };
  const std::size_t corners = 3 * std::size_t{live}, corner_capacity = std::max(3 * triangle_capacity, corners);
  std::vector<std::uint32_t> vertex, opposite;
  vertex.reserve(corner_capacity);
  vertex.resize(corners);
  opposite.reserve(corner_capacity);
  opposite.resize(corners);
  tbb::parallel_for(std::uint32_t{0}, nt, [&](std::uint32_t t) {
    const std::uint32_t i = new_triangle[t];
    if (i == kNoVertex) return;
    for (std::uint32_t k = 0; k < 3; ++k) {
      vertex[3 * i + k] = m.vertex[3 * t + k];
      opposite[3 * i + k] = corner(m.opposite[3 * t + k]);
    }
  });
  std::vector<std::uint32_t> vertex_corner;
  vertex_corner.reserve(m.node.capacity());
  vertex_corner.resize(m.node.size());
  {
    // The old vertex numbers are gone: renumber the corners through the new triangles.
    std::vector<std::uint32_t> old_corner = std::move(m.vertex_corner);
    m.vertex = std::move(vertex);
    m.opposite = std::move(opposite);
    std::fill(vertex_corner.begin(), vertex_corner.end(), kNoCorner);
    for (std::uint32_t v = 0; v < nv; ++v) {
      const std::uint32_t c = old_corner[v];
      if (c != kNoCorner && new_triangle[c / 3] != kNoVertex) {
        const std::uint32_t n = corner(c);
        vertex_corner[m.vertex[n]] = n;
      }
    }
  }
  m.vertex_corner = std::move(vertex_corner);
  return cell_level;
}

std::vector<std::vector<std::uint32_t>> morton_cells(const std::vector<std::uint8_t>& cell_level,
                                                     std::uint32_t cell_vertices, int levels) {
  const auto nv = static_cast<std::uint32_t>(cell_level.size());
  // Cells at level l: 1 + the vertices that start a cell at level l or coarser. The finest
  // level whose cells hold cell_vertices on average.
  std::array<std::uint64_t, 24> at_least{};
  for (std::uint32_t i = 1; i < nv; ++i) ++at_least[cell_level[i]];
  for (int l = 21; l >= 0; --l) at_least[l] += at_least[l + 1];
  int finest = 22;
  for (int l = 1; l <= 22; ++l) {
    if ((1 + at_least[l]) * std::uint64_t{cell_vertices} <= nv) {
      finest = l;
      break;
    }
  }
  std::vector<std::vector<std::uint32_t>> starts(levels);
  for (int k = 0; k < levels; ++k) {
    const int l = std::min(22, finest + k);
    starts[k].reserve(1 + at_least[l] + 1);
    starts[k].push_back(0);
    for (std::uint32_t i = 1; i < nv; ++i) {
      if (cell_level[i] >= l) starts[k].push_back(i);
    }
    starts[k].push_back(nv);
  }
  return starts;
}

CornerMesh build_corner_mesh(const Mesh& mesh) {
  CornerMesh m;
  const std::size_t nt = mesh.triangles.size();
  m.vertex.resize(3 * nt);
  m.opposite.assign(3 * nt, kNoCorner);
  m.vertex_corner.assign(mesh.vertices.size(), kNoCorner);
  m.position.resize(mesh.vertices.size());
  m.node.assign(mesh.vertices.size(), CompactNodeId{0});
  Bounds b;  // relative to the centre, whatever the mesh's origin
  for (const Vec3& p : mesh.vertices) b.extend(p);
  const Vec3 centre = b.empty() ? Vec3{} : b.centre();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    m.position[v] = mesh.vertices[v] - centre;
  }
  for (std::uint32_t t = 0; t < nt; ++t) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t c = 3 * t + i;
      m.vertex[c] = mesh.triangles[t][i];
      if (m.vertex_corner[m.vertex[c]] == kNoCorner) m.vertex_corner[m.vertex[c]] = c;
    }
  }
  // The half-edge facing corner c runs from vertex[next c] to vertex[prev c]; bucketed by
  // their start (a counting sort), (a, b) pairs with the one (b, a) in b's bucket.
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> first(nv + 1, 0), by_start(3 * nt);
  for (std::uint32_t c = 0; c < 3 * nt; ++c) ++first[m.vertex[CornerMesh::next(c)] + 1];
  for (std::size_t v = 1; v <= nv; ++v) first[v] += first[v - 1];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::uint32_t c = 0; c < 3 * nt; ++c) by_start[fill[m.vertex[CornerMesh::next(c)]]++] = c;
  }
  const auto to = [&](std::uint32_t c) { return m.vertex[CornerMesh::prev(c)]; };
  tbb::parallel_for(std::uint32_t{0}, static_cast<std::uint32_t>(nv), [&](std::uint32_t a) {
    for (std::uint32_t i = first[a]; i < first[a + 1]; ++i) {
      const std::uint32_t c = by_start[i], b = to(c);
      std::uint32_t same = 0, twins = 0, twin = kNoCorner;
      for (std::uint32_t j = first[a]; j < first[a + 1]; ++j) same += to(by_start[j]) == b ? 1 : 0;
      for (std::uint32_t j = first[b]; j < first[b + 1]; ++j) {
        if (to(by_start[j]) == a) ++twins, twin = by_start[j];
      }
      if (same == 1 && twins == 1) m.opposite[c] = twin;  // else non-manifold: left unlinked
    }
  });
  // Boundary vertices start their corner at the fan's first triangle, so star() is cheap.
  for (std::uint32_t v = 0; v < m.vertex_corner.size(); ++v) {
    std::uint32_t c = m.vertex_corner[v];
    if (c == kNoCorner) continue;
    for (std::size_t guard = 0; guard < 4096; ++guard) {
      const std::uint32_t b = m.swing_back(c);
      if (b == kNoCorner || b == m.vertex_corner[v]) break;
      c = b;
    }
    m.vertex_corner[v] = c;
  }
  return m;
}

void mark_rings(const CornerMesh& m, std::vector<std::uint8_t>& level, int rings) {
  for (int ring = 1; ring <= rings; ++ring) {
    std::vector<std::uint8_t> next = level;
    tbb::parallel_for(std::size_t{0}, m.triangles(), [&](std::size_t t) {
      if (m.hole(static_cast<std::uint32_t>(t))) return;
      const std::uint32_t* tv = &m.vertex[3 * t];
      if (level[tv[0]] != ring && level[tv[1]] != ring && level[tv[2]] != ring) return;
      for (int k = 0; k < 3; ++k) {  // every writer writes the same value
        std::atomic_ref<std::uint8_t> at(next[tv[k]]);
        if (at.load(std::memory_order_relaxed) == 0) at.store(static_cast<std::uint8_t>(ring + 1), std::memory_order_relaxed);
      }
    });
    level = std::move(next);
  }
}

void compact_corner_mesh(CornerMesh& m, std::initializer_list<std::vector<std::uint32_t>*> per_vertex,
                         std::vector<std::uint32_t>& vertex_refs, std::vector<std::uint32_t>& triangle_refs) {
  const std::size_t nv = m.vertices(), nt = m.triangles();
  std::vector<std::uint32_t> new_t(nt, kNoVertex), new_v(nv, kNoVertex);
  std::uint32_t live_t = 0, live_v = 0;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (m.hole(t)) continue;
    new_t[t] = live_t++;
    for (std::uint32_t c = 3 * t; c < 3 * t + 3; ++c) new_v[m.vertex[c]] = 0;  // used
  }
  for (std::uint32_t v = 0; v < nv; ++v)
    if (new_v[v] == 0) new_v[v] = live_v++;
  CornerMesh out;
  out.nodes = m.nodes;
  out.position = {};
  out.node.resize(live_v);
  out.vertex_corner.assign(live_v, kNoCorner);
  for (std::uint32_t v = 0; v < nv; ++v)
    if (new_v[v] != kNoVertex) out.node[new_v[v]] = m.node[v];
  for (std::vector<std::uint32_t>* a : per_vertex) {
    std::vector<std::uint32_t> kept(live_v);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (new_v[v] != kNoVertex) kept[new_v[v]] = (*a)[v];
    *a = std::move(kept);
  }
  out.vertex.resize(3 * std::size_t{live_t});
  out.opposite.resize(3 * std::size_t{live_t});
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (new_t[t] == kNoVertex) continue;
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t c = 3 * new_t[t] + k, o = m.opposite[3 * t + k];
      out.vertex[c] = new_v[m.vertex[3 * t + k]];
      out.opposite[c] = o == kNoCorner ? kNoCorner : 3 * new_t[o / 3] + o % 3;
      if (out.vertex_corner[out.vertex[c]] == kNoCorner) out.vertex_corner[out.vertex[c]] = c;
    }
  }
  for (std::uint32_t& v : vertex_refs)
    if (v != kNoVertex) v = new_v[v];
  for (std::uint32_t& t : triangle_refs)
    if (t != kNoVertex) t = new_t[t];
  m = std::move(out);
}

}  // namespace crust::replay
