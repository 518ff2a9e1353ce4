#include "mesh/patch_retriangulation.hpp"

#include "crust/mesh/mesh_queries.hpp"
#include "mesh/fold_test.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_face_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

namespace crust {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
constexpr PointId kSteiner = 0xffffffffu;  // a vertex CGAL made (crossing constraints)
struct VertexInfo {
  PointId id = kSteiner;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, K>;  // nesting level, -1 unset
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

std::uint64_t half_edge(PointId a, PointId b) { return (std::uint64_t{a} << 32) | b; }

using detail::has_vertex;

bool has_half_edge(const Triangle& t, PointId a, PointId b) {
  for (int k = 0; k < 3; ++k) {
    if (t[k] == a && t[(k + 1) % 3] == b) return true;
  }
  return false;
}

/// Whether a triangle outside the (sorted) patch has the edge (a, b).
bool edge_outside_patch(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                        const std::vector<FaceId>& patch, PointId a, PointId b) {
  for (const FaceId g : vt.of(a)) {
    if (!std::binary_search(patch.begin(), patch.end(), g) && has_vertex(triangles[g], b)) return true;
  }
  return false;
}

using detail::triangle_normal_of;

/// Triangles inside the constrained loop: odd nesting level, counted from the infinite face.
void mark_nesting(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  std::vector<std::pair<Cdt::Face_handle, int>> border{{cdt.infinite_face(), 0}};
  while (!border.empty()) {
    const auto [start, level] = border.back();
    border.pop_back();
    if (start->info() != -1) continue;
    std::vector<Cdt::Face_handle> queue{start};
    start->info() = level;
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.back();
      queue.pop_back();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (n->info() != -1) continue;
        if (cdt.is_constrained({f, i})) {
          border.push_back({n, level + 1});
        } else {
          n->info() = level;
          queue.push_back(n);
        }
      }
    }
  }
}

}  // namespace

std::vector<FaceId> triangles_at(const VertexTriangles& vt, std::vector<PointId> vertices) {
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<FaceId> patch;
  for (const PointId v : vertices) patch.insert(patch.end(), vt.of(v).begin(), vt.of(v).end());
  std::sort(patch.begin(), patch.end());
  patch.erase(std::unique(patch.begin(), patch.end()), patch.end());
  return patch;
}

std::vector<FaceId> grow_patch(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                               const std::vector<FaceId>& patch) {
  std::vector<PointId> vertices;
  for (const FaceId f : patch) vertices.insert(vertices.end(), triangles[f].begin(), triangles[f].end());
  return triangles_at(vt, std::move(vertices));
}

std::vector<FaceId> triangles_around(const std::vector<Triangle>& triangles, const VertexTriangles& vt, FaceId t,
                                     int rings) {
  std::vector<FaceId> patch{t};
  for (int r = 0; r < rings; ++r) patch = grow_patch(triangles, vt, patch);
  return patch;
}

std::optional<PatchOutline> patch_outline(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                                          const std::vector<FaceId>& patch) {
  const auto in_patch = [&](FaceId f) { return std::binary_search(patch.begin(), patch.end(), f); };
  std::unordered_set<std::uint64_t> halves;
  for (const FaceId f : patch) {
    for (int k = 0; k < 3; ++k) halves.insert(half_edge(triangles[f][k], triangles[f][(k + 1) % 3]));
  }
  // Boundary half-edges: shared with the rest of the mesh (the outer loop) or with nothing
  // (a hole of the mesh, filled).
  std::unordered_map<PointId, PointId> outer_next;
  std::unordered_set<PointId> vertices;
  for (const FaceId f : patch) {
    for (int k = 0; k < 3; ++k) {
      const PointId a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      vertices.insert(a);
      if (halves.contains(half_edge(b, a))) continue;
      bool shared = false;
      for (const FaceId g : vt.of(b)) shared = shared || (!in_patch(g) && has_half_edge(triangles[g], b, a));
      if (shared && !outer_next.emplace(a, b).second) return std::nullopt;  // the loop touches itself
    }
  }
  if (outer_next.size() < 3) return std::nullopt;
  std::vector<PointId> loop{outer_next.begin()->first};
  while (loop.size() <= outer_next.size()) {
    const auto it = outer_next.find(loop.back());
    if (it == outer_next.end()) return std::nullopt;
    if (it->second == loop.front()) break;
    loop.push_back(it->second);
  }
  if (loop.size() != outer_next.size()) return std::nullopt;  // more than one loop
  std::vector<PointId> inner;
  for (const PointId v : vertices) {
    if (outer_next.contains(v)) continue;
    for (const FaceId g : vt.of(v)) {
      if (!in_patch(g)) return std::nullopt;  // its star reaches outside: not inside the loop
    }
    inner.push_back(v);
  }
  std::sort(inner.begin(), inner.end());
  return PatchOutline{std::move(loop), std::move(inner), std::move(outer_next)};
}


std::optional<std::vector<Triangle>> retriangulate_patch(const std::vector<Vec3>& points,
                                                         const std::vector<Triangle>& triangles,
                                                         const VertexTriangles& vt, const std::vector<FaceId>& patch,
                                                         const Vec3& normal) {
  if (!(norm(normal) > 0) || patch.empty()) return std::nullopt;
  const std::optional<PatchOutline> outline = patch_outline(triangles, vt, patch);
  if (!outline) return std::nullopt;
  const std::vector<PointId>& loop = outline->loop;
  const std::vector<PointId>& inner = outline->inner;
  const std::unordered_map<PointId, PointId>& outer_next = outline->outer_next;

  const Vec3 n = normalized(normal);
  const Vec3 e1 = normalized(cross(n, std::fabs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
  const Vec3 e2 = cross(n, e1);
  const Vec3 o = points[loop.front()];
  const auto project = [&](PointId v) { return K::Point_2(dot(points[v] - o, e1), dot(points[v] - o, e2)); };
  double area = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const K::Point_2 a = project(loop[i]), b = project(loop[(i + 1) % loop.size()]);
    area += a.x() * b.y() - a.y() * b.x();
  }
  if (!(area > 0)) return std::nullopt;  // the loop turns the wrong way round the normal

  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles;
  for (const PointId v : loop) {
    handles.push_back(cdt.insert(project(v)));
    if (handles.back()->info().id != kSteiner) return std::nullopt;  // two loop vertices on one point
    handles.back()->info().id = v;
  }
  for (std::size_t i = 0; i < handles.size(); ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % handles.size()]);
  for (const PointId v : inner) {
    const Cdt::Vertex_handle h = cdt.insert(project(v));
    if (h->info().id != kSteiner) return std::nullopt;  // on the same point as another vertex
    h->info().id = v;
  }
  if (cdt.number_of_vertices() != loop.size() + inner.size()) return std::nullopt;
  mark_nesting(cdt);
  std::vector<Triangle> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info() % 2 != 1) continue;
    const Triangle t{f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id};
    if (t[0] == kSteiner || t[1] == kSteiner || t[2] == kSteiner) return std::nullopt;
    out.push_back(t);
  }
  if (out.size() != loop.size() + 2 * inner.size() - 2) return std::nullopt;  // a point outside the loop
  // A new edge between two loop vertices must not exist outside the patch already.
  for (const Triangle& t : out) {
    for (int k = 0; k < 3; ++k) {
      const PointId a = t[k], b = t[(k + 1) % 3];
      if (!outer_next.contains(a) || !outer_next.contains(b)) continue;
      if (outer_next.at(a) == b || outer_next.at(b) == a) continue;
      if (edge_outside_patch(triangles, vt, patch, a, b)) return std::nullopt;
    }
  }
  return out;
}

int orientation(const std::array<double, 2>& a, const std::array<double, 2>& b, const std::array<double, 2>& c) {
  return static_cast<int>(CGAL::orientation(K::Point_2(a[0], a[1]), K::Point_2(b[0], b[1]), K::Point_2(c[0], c[1])));
}

namespace {

/// Folded triangles among `region`; neighbours are looked up in the vertex rows and among
/// the patch's slots (whose triangles may have been replaced since the rows were made).
std::size_t folds_among(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                        const VertexTriangles& vt, const std::vector<FaceId>& patch, const std::vector<FaceId>& region) {
  std::size_t folds = 0;
  std::vector<FaceId> near;
  const auto candidates = [&](PointId a) -> const std::vector<FaceId>& {
    near.assign(vt.of(a).begin(), vt.of(a).end());
    near.insert(near.end(), patch.begin(), patch.end());
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    return near;
  };
  for (const FaceId t : region) folds += detail::folded_among(points, triangles, t, candidates) ? 1 : 0;
  return folds;
}

/// Whether the edge (a, b) exists among `region` or outside the patch (through the rows).
bool edge_exists(const std::vector<Triangle>& triangles, const VertexTriangles& vt, const std::vector<FaceId>& patch,
                 PointId a, PointId b) {
  for (const FaceId g : patch) {
    if (has_vertex(triangles[g], a) && has_vertex(triangles[g], b)) return true;
  }
  return edge_outside_patch(triangles, vt, patch, a, b);
}

/// Flips edges inside the patch while a flip leaves fewer folded triangles in `region`.
std::size_t flip_patch(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, const VertexTriangles& vt,
                       const std::vector<FaceId>& patch, const std::vector<FaceId>& region, std::size_t folds) {
  for (int round = 0; round < 8 && folds > 0; ++round) {
    bool improved = false;
    for (std::size_t i = 0; i < patch.size() && folds > 0; ++i) {
      for (std::size_t j = i + 1; j < patch.size() && folds > 0; ++j) {
        Triangle& t1 = triangles[patch[i]];
        Triangle& t2 = triangles[patch[j]];
        for (int k = 0; k < 3; ++k) {  // t1 = (a, b, c), t2 = (b, a, d)
          const PointId a = t1[k], b = t1[(k + 1) % 3], c = t1[(k + 2) % 3];
          int m = 0;
          while (m < 3 && !(t2[m] == b && t2[(m + 1) % 3] == a)) ++m;
          if (m == 3) continue;
          const PointId d = t2[(m + 2) % 3];
          if (c == d || edge_exists(triangles, vt, patch, c, d)) break;
          const Triangle old1 = t1, old2 = t2;
          t1 = {c, a, d}, t2 = {d, b, c};
          const std::size_t after = folds_among(points, triangles, vt, patch, region);
          if (after < folds) {
            folds = after, improved = true;
          } else {
            t1 = old1, t2 = old2;
          }
          break;
        }
      }
    }
    if (!improved) break;
  }
  return folds;
}

}  // namespace

std::size_t unfold_by_patches(const std::vector<Vec3>& points, std::vector<Triangle>& triangles,
                              const std::vector<Vec3>* plane_normals) {
  for (int batch = 0; batch < 4; ++batch) {
    const VertexTriangles vt = vertex_triangles(triangles, points.size());
    const std::vector<FaceId> folds = folded_triangles(points, triangles, vt);
    if (folds.empty()) return 0;
    // Patches that share no vertex, replaced in one batch; then the rows are rebuilt.
    std::vector<char> touched(points.size(), 0);
    bool changed = false;
    for (const FaceId f : folds) {
      if (touched[triangles[f][0]] || touched[triangles[f][1]] || touched[triangles[f][2]]) continue;
      for (int rings = 1; rings <= 3; ++rings) {
        const std::vector<FaceId> patch = triangles_around(triangles, vt, f, rings);
        bool free = true;
        Vec3 normal{0, 0, 0};
        for (const FaceId g : patch) {
          for (const PointId v : triangles[g]) {
            free = free && !touched[v];
            if (plane_normals && norm((*plane_normals)[v]) > 0) normal += normalized((*plane_normals)[v]);
          }
          if (!plane_normals) normal += triangle_normal_of(points, triangles[g]);
        }
        if (!free) break;
        const std::optional<std::vector<Triangle>> r = retriangulate_patch(points, triangles, vt, patch, normal);
        if (!r || r->size() != patch.size()) continue;  // (a patch without holes keeps its count)
        // Kept when fewer triangles of the patch and around it are folded.
        std::vector<FaceId> region = triangles_around(triangles, vt, f, rings + 1);
        const std::size_t before = folds_among(points, triangles, vt, patch, region);
        std::vector<Triangle> old(patch.size());
        for (std::size_t i = 0; i < patch.size(); ++i) old[i] = triangles[patch[i]], triangles[patch[i]] = (*r)[i];
        const std::size_t after = folds_among(points, triangles, vt, patch, region);
        if (flip_patch(points, triangles, vt, patch, region, after) >= before) {
          for (std::size_t i = 0; i < patch.size(); ++i) triangles[patch[i]] = old[i];
          continue;
        }
        for (std::size_t i = 0; i < patch.size(); ++i) {
          for (const PointId v : old[i]) touched[v] = 1;
        }
        changed = true;
        break;
      }
    }
    if (!changed) break;
  }
  const VertexTriangles vt = vertex_triangles(triangles, points.size());
  return folded_triangles(points, triangles, vt).size();
}

}  // namespace crust
