// The only translation unit that builds a CGAL triangulation.
#include "crust/core/delaunay.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>

#include "crust/util/error.hpp"

namespace crust {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<PointId, K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<CellId, K, CGAL::Delaunay_triangulation_cell_base_3<K>>;
using SequentialDt =
    CGAL::Delaunay_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Sequential_tag>>;
#ifdef CGAL_LINKED_WITH_TBB
using ParallelDt =
    CGAL::Delaunay_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>>;
#endif

std::vector<std::pair<K::Point_3, PointId>> cgal_input(const std::vector<Vec3>& points) {
  std::vector<std::pair<K::Point_3, PointId>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(K::Point_3(points[i].x, points[i].y, points[i].z), static_cast<PointId>(i));
  return input;
}

void check_dimension(int dimension, std::size_t points) {
  if (dimension == 3) return;
  if (dimension == 2) throw geometry_error("all " + std::to_string(points) + " points are coplanar: no volume to tetrahedronize");
  if (dimension == 1) throw geometry_error("all " + std::to_string(points) + " points are collinear");
  throw geometry_error("fewer than 4 distinct points");
}

// Cell ids follow the cells' smallest point id (a counting sort): the points are in
// Morton order, so cells that are near in space get near ids and every later pass over
// cells, faces and triangles walks memory mostly in order.
template <class Dt>
Tetrahedra export_cells(Dt& dt, std::size_t point_count, DelaunayStats* stats) {
  const auto min_vertex = [](auto c) {
    return std::min({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
  };
  std::vector<CellId> first(point_count + 1, 0);
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) ++first[min_vertex(c) + 1];
  for (std::size_t p = 0; p < point_count; ++p) first[p + 1] += first[p];
  const CellId count = first[point_count];
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
    c->info() = dt.is_infinite(c) ? kNone : first[min_vertex(c)]++;
  Tetrahedra tets;
  tets.vertices.resize(count);
  tets.neighbours.resize(count);
  std::size_t hull = 0;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    const CellId id = c->info();
    for (int i = 0; i < 4; ++i) {
      tets.vertices[id][i] = c->vertex(i)->info();
      tets.neighbours[id][i] = c->neighbor(i)->info();
      hull += tets.neighbours[id][i] == kNone;
    }
  }
  if (stats) {
    stats->cells = count;
    stats->hull_faces = hull;
  }
  return tets;
}

template <class Dt, class... LockArgs>
Tetrahedra build(const std::vector<Vec3>& points, DelaunayStats* stats, LockArgs... lock) {
  Tetrahedra tets;
  {
    auto input = cgal_input(points);
    Dt dt(input.begin(), input.end(), lock...);
    std::vector<std::pair<K::Point_3, PointId>>().swap(input);
    check_dimension(dt.dimension(), points.size());
    if (dt.number_of_vertices() != points.size())
      throw geometry_error("the Delaunay tetrahedronization lost points (duplicates were not merged)");
    tets = export_cells(dt, points.size(), stats);
  }  // the CGAL triangulation is released here, before the next stages allocate
  return tets;
}

}  // namespace

Tetrahedra delaunay_tetrahedralize(const std::vector<Vec3>& points, DelaunayMode mode, int threads,
                                   DelaunayStats* stats) {
  if (points.size() < 4)
    throw geometry_error("fewer than 4 distinct points (" + std::to_string(points.size()) + ")");
  // auto: parallel from 4 threads on. On 2 cores the parallel build gains ~10% on an idle
  // machine and loses ~75% when another process takes a core (docs/BENCHMARKS.md).
  bool parallel = threads > 1 && (mode == DelaunayMode::parallel || (mode == DelaunayMode::automatic && threads >= 4));
#ifndef CGAL_LINKED_WITH_TBB
  parallel = false;
#endif
  if (stats) stats->parallel = parallel;
#ifdef CGAL_LINKED_WITH_TBB
  if (parallel) {
    Bounds b;
    for (const auto& p : points) b.extend(p);
    typename ParallelDt::Lock_data_structure locks(
        CGAL::Bbox_3(b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z), 50);
    return build<ParallelDt>(points, stats, &locks);
  }
#endif
  return build<SequentialDt>(points, stats);
}

}  // namespace crust
