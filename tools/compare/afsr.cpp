// CGAL Advancing Front Surface Reconstruction with its defaults (radius ratio bound 5,
// beta pi/6), the reconstructor the thesis compared against as "INRIA".
#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "peer_io.hpp"

int main(int argc, char** argv) {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  return crust::compare::run_peer(argc, argv, "afsr", [](std::vector<crust::Vec3>&& v) {
    std::vector<Point> points;
    points.reserve(v.size());
    for (const crust::Vec3& p : v) points.emplace_back(p.x, p.y, p.z);
    std::vector<std::array<std::size_t, 3>> facets;
    CGAL::advancing_front_surface_reconstruction(points.begin(), points.end(), std::back_inserter(facets));
    return crust::compare::interpolating_mesh(std::move(v), facets);
  });
}
