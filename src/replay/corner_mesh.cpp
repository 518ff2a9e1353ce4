#include "replay/corner_mesh.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "crust/morton.hpp"

namespace crust::replay {

void CornerMesh::star(std::uint32_t v, std::vector<std::uint32_t>& out) const {
  out.clear();
  const std::uint32_t start = vertex_corner[v];
  if (start == kNoCorner) return;
  std::uint32_t c = start;
  do {
    out.push_back(c);
    c = swing(c);
  } while (c != kNoCorner && c != start && out.size() < 4096);
  if (c == start) return;
  // Open fan: prepend the corners the other way round.
  std::vector<std::uint32_t> back;
  for (c = swing_back(start); c != kNoCorner && back.size() < 4096; c = swing_back(c)) back.push_back(c);
  out.insert(out.begin(), back.rbegin(), back.rend());
}

Vec3 CornerMesh::triangle_normal(std::uint32_t t) const {
  const Vec3 a = pos(vertex[3 * t]), b = pos(vertex[3 * t + 1]), c = pos(vertex[3 * t + 2]);
  return cross(b - a, c - a);
}

void reorder_spatially(CornerMesh& m) {
  const auto nv = static_cast<std::uint32_t>(m.position.size());
  const auto nt = static_cast<std::uint32_t>(m.triangles());
  Bounds b;
  for (const Float3& p : m.position) b.extend({p.x, p.y, p.z});
  // Vertices by Morton code.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(nv);
  for (std::uint32_t v = 0; v < nv; ++v) key[v] = {morton_code(m.pos(v), b), v};
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> new_vertex(nv);
  for (std::uint32_t i = 0; i < nv; ++i) new_vertex[key[i].second] = i;
  {
    std::vector<Float3> position(nv);
    std::vector<std::uint32_t> node(nv);
    for (std::uint32_t i = 0; i < nv; ++i) {
      position[i] = m.position[key[i].second];
      node[i] = m.node[key[i].second];
    }
    m.position = std::move(position);
    m.node = std::move(node);
  }
  key = {};
  for (std::uint32_t& v : m.vertex) v = new_vertex[v];
  // Triangles by their smallest (new) vertex.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order(nt);
  for (std::uint32_t t = 0; t < nt; ++t) {
    order[t] = {std::min({m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]}), t};
  }
  std::sort(order.begin(), order.end());
  std::vector<std::uint32_t> new_triangle(nt);
  for (std::uint32_t i = 0; i < nt; ++i) new_triangle[order[i].second] = i;
  const auto corner = [&](std::uint32_t c) { return c == kNoCorner ? c : 3 * new_triangle[c / 3] + c % 3; };
  std::vector<std::uint32_t> vertex(m.vertex.size()), opposite(m.opposite.size());
  for (std::uint32_t i = 0; i < nt; ++i) {
    const std::uint32_t t = order[i].second;
    for (std::uint32_t k = 0; k < 3; ++k) {
      vertex[3 * i + k] = m.vertex[3 * t + k];
      opposite[3 * i + k] = corner(m.opposite[3 * t + k]);
    }
  }
  std::vector<std::uint32_t> vertex_corner(nv);
  for (std::uint32_t v = 0; v < nv; ++v) vertex_corner[new_vertex[v]] = corner(m.vertex_corner[v]);
  m.vertex = std::move(vertex);
  m.opposite = std::move(opposite);
  m.vertex_corner = std::move(vertex_corner);
}

CornerMesh build_corner_mesh(const Mesh& mesh) {
  CornerMesh m;
  const std::size_t nt = mesh.triangles.size();
  m.vertex.resize(3 * nt);
  m.opposite.assign(3 * nt, kNoCorner);
  m.vertex_corner.assign(mesh.vertices.size(), kNoCorner);
  m.position.resize(mesh.vertices.size());
  Bounds b;  // float32 relative to the centre, whatever the mesh's origin
  for (const Vec3& p : mesh.vertices) b.extend(p);
  const Vec3 centre = b.empty() ? Vec3{} : b.centre();
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 p = mesh.vertices[v] - centre;
    m.position[v] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
  }
  // Half-edges (from, to, corner facing them), sorted to pair (a, b) with (b, a).
  std::vector<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * nt);
  for (std::uint32_t t = 0; t < nt; ++t) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t c = 3 * t + i;
      m.vertex[c] = mesh.triangles[t][i];
      if (m.vertex_corner[m.vertex[c]] == kNoCorner) m.vertex_corner[m.vertex[c]] = c;
    }
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t c = 3 * t + i;
      edges.emplace_back(m.vertex[CornerMesh::next(c)], m.vertex[CornerMesh::prev(c)], c);
    }
  }
  std::sort(edges.begin(), edges.end());
  const auto find = [&](std::uint32_t a, std::uint32_t b) {
    return std::equal_range(edges.begin(), edges.end(), std::make_tuple(a, b, 0u),
                            [](const auto& x, const auto& y) {
                              return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
                            });
  };
  for (const auto& [a, b, c] : edges) {
    if (m.opposite[c] != kNoCorner || a > b) continue;
    const auto same = find(a, b);
    const auto twin = find(b, a);
    if (same.second - same.first != 1 || twin.second - twin.first != 1) continue;  // non-manifold
    const std::uint32_t o = std::get<2>(*twin.first);
    m.opposite[c] = o;
    m.opposite[o] = c;
  }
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

}  // namespace crust::replay
