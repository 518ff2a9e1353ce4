// CGAL Poisson surface reconstruction as in CGAL's tutorial example: normals by jet
// estimation (24 neighbours), oriented by a minimum spanning tree (24 neighbours; points it
// cannot orient are dropped), then poisson_surface_reconstruction_delaunay with the average
// spacing over 6 neighbours and its default mesh criteria. The surface approximates the
// points (its vertices are new).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>

#include "peer_io.hpp"

int main(int argc, char** argv) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  using PointNormal = std::pair<Point, Kernel::Vector_3>;
  return crust::compare::run_peer(argc, argv, "poisson", [](std::vector<crust::Vec3>&& v) {
    std::vector<PointNormal> points;
    points.reserve(v.size());
    for (const crust::Vec3& p : v) points.push_back({Point(p.x, p.y, p.z), {}});
    v = {};
    const auto point_map = CGAL::First_of_pair_property_map<PointNormal>();
    const auto normal_map = CGAL::Second_of_pair_property_map<PointNormal>();
    CGAL::jet_estimate_normals<CGAL::Sequential_tag>(points, 24,
                                                     CGAL::parameters::point_map(point_map).normal_map(normal_map));
    points.erase(CGAL::mst_orient_normals(points, 24, CGAL::parameters::point_map(point_map).normal_map(normal_map)),
                 points.end());
    const double spacing =
        CGAL::compute_average_spacing<CGAL::Sequential_tag>(points, 6, CGAL::parameters::point_map(point_map));
    CGAL::Surface_mesh<Point> surface;
    crust::Mesh mesh;
    if (!CGAL::poisson_surface_reconstruction_delaunay(points.begin(), points.end(), point_map, normal_map, surface,
                                                       spacing)) {
      throw std::runtime_error("poisson_surface_reconstruction_delaunay failed");
    }
    for (const auto vtx : surface.vertices()) {
      const Point& p = surface.point(vtx);
      mesh.vertices.push_back({p.x(), p.y(), p.z()});
    }
    for (const auto f : surface.faces()) {
      crust::Triangle t{};
      int k = 0;
      for (const auto vtx : CGAL::vertices_around_face(surface.halfedge(f), surface)) {
        if (k < 3) t[k] = static_cast<crust::PointId>(vtx.idx());
        ++k;
      }
      if (k == 3) mesh.triangles.push_back(t);
    }
    return mesh;
  });
}
