#include "mesh/embedded_hole_fill.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <array>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "mesh/fold_test.hpp"
#include "mesh/patch_retriangulation.hpp"

namespace crust {

namespace {

using Uv = std::array<double, 2>;

std::uint64_t half_edge(PointId a, PointId b) { return (std::uint64_t{a} << 32) | b; }

/// A hole of the patch: its vertices counter-clockwise seen from the patch's side (the reverse
/// of its triangles' free half-edges) and, per edge loop[i] -> loop[i + 1], the triangle
/// across it.
struct HoleLoop {
  std::vector<PointId> loop;
  std::vector<FaceId> across;
};

/// The hole loops inside the patch; nothing when a loop touches itself.
std::optional<std::vector<HoleLoop>> hole_loops(const std::vector<Triangle>& triangles, const std::vector<FaceId>& patch,
                                                const PatchOutline& outline) {
  std::unordered_set<std::uint64_t> halves;
  for (const FaceId f : patch)
    for (int k = 0; k < 3; ++k) halves.insert(half_edge(triangles[f][k], triangles[f][(k + 1) % 3]));
  std::unordered_map<PointId, std::pair<PointId, FaceId>> next;  // b -> a for a free half-edge a -> b of f
  for (const FaceId f : patch) {
    for (int k = 0; k < 3; ++k) {
      const PointId a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      if (halves.contains(half_edge(b, a))) continue;
      const auto outer = outline.outer_next.find(a);
      if (outer != outline.outer_next.end() && outer->second == b) continue;
      if (!next.emplace(b, std::pair{a, f}).second) return std::nullopt;
    }
  }
  std::vector<HoleLoop> loops;
  while (!next.empty()) {
    HoleLoop hole{{next.begin()->first}, {}};
    for (;;) {
      const auto it = next.find(hole.loop.back());
      if (it == next.end()) return std::nullopt;
      const auto [to, face] = it->second;
      next.erase(it);
      hole.across.push_back(face);
      if (to == hole.loop.front()) break;
      hole.loop.push_back(to);
    }
    if (hole.loop.size() < 3) return std::nullopt;
    loops.push_back(std::move(hole));
  }
  return loops;
}

/// Positions of the embedding: outer loop vertices on the unit circle by arc length, every
/// other vertex (and each hole's centre, numbered after the vertices) at the mean of its
/// neighbours, solved as one sparse Laplace system.
std::optional<std::unordered_map<PointId, Uv>> embed(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                                     const std::vector<FaceId>& patch, const PatchOutline& outline,
                                                     const std::vector<HoleLoop>& holes) {
  std::unordered_map<PointId, Uv> uv;
  double length = 0;
  std::vector<double> at{0};
  for (std::size_t i = 0; i < outline.loop.size(); ++i) {
    length += norm(points[outline.loop[(i + 1) % outline.loop.size()]] - points[outline.loop[i]]);
    at.push_back(length);
  }
  if (!(length > 0)) return std::nullopt;
  for (std::size_t i = 0; i < outline.loop.size(); ++i) {
    const double angle = 2 * std::numbers::pi * at[i] / length;
    uv[outline.loop[i]] = {std::cos(angle), std::sin(angle)};
  }
  // Unknowns: the inner vertices, then one centre per hole (ids past every point).
  std::unordered_map<PointId, int> unknown;
  for (const PointId v : outline.inner) unknown.emplace(v, static_cast<int>(unknown.size()));
  const auto centre = [&](std::size_t h) { return static_cast<PointId>(points.size() + h); };
  for (std::size_t h = 0; h < holes.size(); ++h) unknown.emplace(centre(h), static_cast<int>(unknown.size()));
  std::unordered_set<std::uint64_t> edges;  // undirected, each once
  const auto add_edge = [&](PointId a, PointId b) { edges.insert(half_edge(std::min(a, b), std::max(a, b))); };
  for (const FaceId f : patch)
    for (int k = 0; k < 3; ++k) add_edge(triangles[f][k], triangles[f][(k + 1) % 3]);
  for (std::size_t h = 0; h < holes.size(); ++h)
    for (const PointId v : holes[h].loop) add_edge(v, centre(h));
  const auto n = static_cast<Eigen::Index>(unknown.size());
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(n, 2);
  const auto couple = [&](PointId a, PointId b) {  // a's row gets its neighbour b
    const auto ia = unknown.find(a);
    if (ia == unknown.end()) return;
    entries.emplace_back(ia->second, ia->second, 1.0);
    const auto ib = unknown.find(b);
    if (ib != unknown.end()) {
      entries.emplace_back(ia->second, ib->second, -1.0);
    } else {
      rhs(ia->second, 0) += uv.at(b)[0];
      rhs(ia->second, 1) += uv.at(b)[1];
    }
  };
  for (const std::uint64_t e : edges) {
    const auto a = static_cast<PointId>(e >> 32), b = static_cast<PointId>(e & 0xffffffffu);
    couple(a, b);
    couple(b, a);
  }
  Eigen::SparseMatrix<double> laplace(n, n);
  laplace.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(laplace);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixX2d x = solver.solve(rhs);
  for (const auto& [v, i] : unknown) uv[v] = {x(i, 0), x(i, 1)};
  return uv;
}

Vec3 unit_normal(const std::vector<Vec3>& points, const Triangle& t) {
  return normalized(detail::triangle_normal_of(points, t));
}

/// Triangulates a hole that is a simple polygon in the embedding by clipping ears: an ear is
/// valid when it turns counter-clockwise in the embedding with no other corner inside or on
/// it (so the result is a triangulation of the polygon, whatever the shape in space), and of
/// the valid ears the one whose normal in space turns least against the triangles across its
/// two edges is cut first (the thesis's neighbour-angle evaluation, 9.3). Nothing when no
/// ear is valid (the polygon is not simple in floating point).
std::optional<std::vector<Triangle>> clip_ears(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                               const HoleLoop& hole, const std::unordered_map<PointId, Uv>& uv) {
  std::vector<PointId> ring = hole.loop;
  std::vector<Vec3> across;  // per ring edge ring[i] -> ring[i + 1]: the unit normal across it
  for (const FaceId f : hole.across) across.push_back(unit_normal(points, triangles[f]));
  std::vector<Triangle> out;
  while (ring.size() > 3) {
    const std::size_t n = ring.size();
    std::size_t best = n;
    double best_turn = 0;
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t p = (s + n - 1) % n, q = (s + 1) % n;
      const Uv &a = uv.at(ring[p]), &b = uv.at(ring[s]), &c = uv.at(ring[q]);
      if (orientation(a, b, c) <= 0) continue;
      bool empty = true;
      for (std::size_t k = 0; k < n && empty; ++k) {
        if (k == p || k == s || k == q) continue;
        const Uv& x = uv.at(ring[k]);
        empty = orientation(a, b, x) < 0 || orientation(b, c, x) < 0 || orientation(c, a, x) < 0;
      }
      if (!empty) continue;
      const Vec3 normal = unit_normal(points, {ring[p], ring[s], ring[q]});
      const double turn = norm(normal) > 0 ? std::max(angle_between(normal, across[p]), angle_between(normal, across[s]))
                                           : std::numbers::pi;  // degenerate in space: last
      if (best == n || turn < best_turn) best = s, best_turn = turn;
    }
    if (best == n) return std::nullopt;
    const std::size_t p = (best + n - 1) % n, q = (best + 1) % n;
    out.push_back({ring[p], ring[best], ring[q]});
    across[p] = unit_normal(points, out.back());
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(best));
    across.erase(across.begin() + static_cast<std::ptrdiff_t>(best));
  }
  if (orientation(uv.at(ring[0]), uv.at(ring[1]), uv.at(ring[2])) <= 0) return std::nullopt;
  out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

}  // namespace

std::optional<std::vector<Triangle>> fill_holes_in_embedding(const std::vector<Vec3>& points,
                                                             const std::vector<Triangle>& triangles,
                                                             const VertexTriangles& vt,
                                                             const std::vector<FaceId>& patch) {
  const std::optional<PatchOutline> outline = patch_outline(triangles, vt, patch);
  if (!outline) return std::nullopt;
  const std::optional<std::vector<HoleLoop>> holes = hole_loops(triangles, patch, *outline);
  if (!holes || holes->empty()) return std::nullopt;
  const std::optional<std::unordered_map<PointId, Uv>> uv = embed(points, triangles, patch, *outline, *holes);
  if (!uv) return std::nullopt;
  // Valid only when every triangle of the patch, and of each hole's cone, turns the same way.
  const auto ccw = [&](PointId a, PointId b, PointId c) { return orientation(uv->at(a), uv->at(b), uv->at(c)) > 0; };
  for (const FaceId f : patch)
    if (!ccw(triangles[f][0], triangles[f][1], triangles[f][2])) return std::nullopt;
  std::vector<Triangle> out;
  for (std::size_t h = 0; h < holes->size(); ++h) {
    const std::vector<PointId>& loop = (*holes)[h].loop;
    const auto centre = static_cast<PointId>(points.size() + h);
    for (std::size_t i = 0; i < loop.size(); ++i)
      if (!ccw(loop[i], loop[(i + 1) % loop.size()], centre)) return std::nullopt;
    const std::optional<std::vector<Triangle>> pieces = clip_ears(points, triangles, (*holes)[h], *uv);
    if (!pieces) return std::nullopt;
    // A new edge is new to the mesh: inside the patch the embedding sees to that, but a hole
    // vertex on the outer loop may have the edge outside the patch.
    for (const Triangle& t : *pieces)
      for (int k = 0; k < 3; ++k) {
        const PointId a = t[k], b = t[(k + 1) % 3];
        const auto it = std::find(loop.begin(), loop.end(), a);
        if (loop[(static_cast<std::size_t>(it - loop.begin()) + 1) % loop.size()] == b) continue;  // a hole edge
        for (const FaceId g : vt.of(a))
          if (triangles[g][0] == b || triangles[g][1] == b || triangles[g][2] == b) return std::nullopt;
      }
    out.insert(out.end(), pieces->begin(), pieces->end());
  }
  return out;
}

}  // namespace crust
