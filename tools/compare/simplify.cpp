// The clean family of issue 37's benchmark: a mesh decimated by CGAL's edge collapse
// (Surface_mesh_simplification, Lindstrom-Turk placement) to a fraction of its edges, whose
// vertices are then a clean, detailed point set with nothing to denoise.
//   compare_simplify IN(.off|.ply|.obj) OUT.ply RATIO     (RATIO in (0, 1]: edges kept)
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>

#include "crust/io/mesh_io.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN OUT.ply RATIO\n", argv[0]);
    return 2;
  }
  using Point = CGAL::Simple_cartesian<double>::Point_3;
  using SurfaceMesh = CGAL::Surface_mesh<Point>;
  try {
    const crust::Mesh in = crust::read_mesh(argv[1]);
    SurfaceMesh m;
    std::vector<SurfaceMesh::Vertex_index> v;
    for (const crust::Vec3& p : in.vertices) v.push_back(m.add_vertex(Point(p.x, p.y, p.z)));
    std::size_t skipped = 0;
    for (const crust::Triangle& t : in.triangles)
      skipped += m.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face() ? 1 : 0;
    CGAL::Surface_mesh_simplification::Count_ratio_stop_predicate<SurfaceMesh> stop(std::atof(argv[3]));
    CGAL::Surface_mesh_simplification::edge_collapse(m, stop);
    m.collect_garbage();
    crust::Mesh out;
    out.origin = in.origin;
    std::map<SurfaceMesh::Vertex_index, crust::PointId> id;
    for (const auto vi : m.vertices()) {
      id[vi] = static_cast<crust::PointId>(out.vertices.size());
      const Point& p = m.point(vi);
      out.vertices.push_back({p.x(), p.y(), p.z()});
    }
    for (const auto f : m.faces()) {
      crust::Triangle t{};
      int i = 0;
      for (const auto vi : CGAL::vertices_around_face(m.halfedge(f), m)) t[i++ % 3] = id[vi];
      out.triangles.push_back(t);
    }
    crust::write_mesh(argv[2], out);
    std::printf("{\"vertices\": %zu, \"triangles\": %zu, \"faces_skipped\": %zu}\n", out.vertices.size(),
                out.triangles.size(), skipped);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "simplify: %s\n", e.what());
    return 1;
  }
}
