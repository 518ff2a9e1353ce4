// The bare Delaunay build: CGAL's sequential Delaunay_triangulation_3 of the points (the
// kernel and the range insertion crust's core uses, with a point number per vertex), and
// nothing else, the physical floor of a Delaunay-based reconstruction (issue 18). Writes the
// points without triangles.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include "peer_io.hpp"

int main(int argc, char** argv) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
  using Dt = CGAL::Delaunay_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb>>;
  return crust::compare::run_peer(argc, argv, "delaunay", [](std::vector<crust::Vec3>&& v) {
    std::vector<std::pair<K::Point_3, std::uint32_t>> points;
    points.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) points.emplace_back(K::Point_3(v[i].x, v[i].y, v[i].z), i);
    const Dt dt(points.begin(), points.end());
    if (dt.number_of_finite_cells() == 0) throw std::runtime_error("no tetrahedra");
    return crust::compare::interpolating_mesh(std::move(v), std::vector<std::array<std::size_t, 3>>{});
  });
}
