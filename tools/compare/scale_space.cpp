// CGAL Scale-Space surface reconstruction as in CGAL's example (scale_space.cpp): 4 scale
// increases (jet smoothing), then the default mesher; the triangles index the original
// points, so the surface interpolates them.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Scale_space_surface_reconstruction_3.h>

#include "peer_io.hpp"

int main(int argc, char** argv) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Reconstruction = CGAL::Scale_space_surface_reconstruction_3<Kernel>;
  return crust::compare::run_peer(argc, argv, "scale_space", [](std::vector<crust::Vec3>&& v) {
    std::vector<Kernel::Point_3> points;
    points.reserve(v.size());
    for (const crust::Vec3& p : v) points.emplace_back(p.x, p.y, p.z);
    Reconstruction reconstruct(points.begin(), points.end());
    reconstruct.increase_scale(4);
    reconstruct.reconstruct_surface();
    return crust::compare::interpolating_mesh(std::move(v),
                                              std::vector(reconstruct.facets_begin(), reconstruct.facets_end()));
  });
}
