// The streamed inspection (crust inspect of a mesh of any size) against inspect_mesh: the
// same topology, components, boundary loops and input coverage on meshes with every kind
// of defect, with a memory allowance small enough that every sort spills runs to disk; and
// on a tileset, whose tiles join by their grid points.
#include <gtest/gtest.h>

#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/tileset.hpp"
#include "crust/io/mesh_stream.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/mesh/streamed_inspect.hpp"
#include "crust/pipeline/inspect_file.hpp"
#include "support/meshes.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

Inspection streamed(const std::filesystem::path& file, const test::TempDir& dir, std::size_t memory,
                    const std::vector<Vec3>* points = nullptr, double step = 0) {
  InspectOptions options;
  options.input_tolerance = step;
  StreamedInspector inspector(dir.path(), memory, options, mesh_stream_info(file).vertices);
  if (points) inspector.match_inputs();
  stream_mesh_triangles(file, [&](const auto& k, const auto& p) { inspector.add(k, p); });
  if (points)
    for (const Vec3& p : *points) inspector.add_input_point(position_key(p, step));
  return inspector.finish();
}

void expect_same(const Inspection& a, const Inspection& b) {
  const Topology &x = a.topology, &y = b.topology;
  EXPECT_EQ(x.vertices, y.vertices);
  EXPECT_EQ(x.referenced_vertices, y.referenced_vertices);
  EXPECT_EQ(x.triangles, y.triangles);
  EXPECT_EQ(x.edges, y.edges);
  EXPECT_EQ(x.boundary_edges, y.boundary_edges);
  EXPECT_EQ(x.nonmanifold_edges, y.nonmanifold_edges);
  EXPECT_EQ(x.nonmanifold_vertices, y.nonmanifold_vertices);
  EXPECT_EQ(x.inconsistent_edges, y.inconsistent_edges);
  EXPECT_EQ(x.degenerate_triangles, y.degenerate_triangles);
  EXPECT_EQ(x.duplicate_triangles, y.duplicate_triangles);
  EXPECT_EQ(x.boundary_loops, y.boundary_loops);
  EXPECT_EQ(x.components, y.components);
  EXPECT_EQ(x.euler_characteristic, y.euler_characteristic);
  EXPECT_EQ(a.largest_loops, b.largest_loops);
  ASSERT_EQ(a.components.size(), b.components.size());
  for (std::size_t i = 0; i < a.components.size(); ++i) {
    EXPECT_EQ(a.components[i].triangles, b.components[i].triangles) << i;
    EXPECT_EQ(a.components[i].closed, b.components[i].closed) << i;
    EXPECT_EQ(a.components[i].orientable, b.components[i].orientable) << i;
    EXPECT_EQ(a.components[i].euler, b.components[i].euler) << i;
    EXPECT_EQ(a.components[i].genus, b.components[i].genus) << i;
  }
}

/// A Moebius strip of n quads (non-orientable, one boundary loop).
Mesh moebius(std::size_t n) {
  Mesh m;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 2 * M_PI * static_cast<double>(i) / static_cast<double>(n);
    for (const double s : {-0.3, 0.3}) {
      const double r = 1 + s * std::cos(t / 2);
      m.vertices.push_back({r * std::cos(t), r * std::sin(t), s * std::sin(t / 2)});
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<PointId>(2 * i), b = a + 1;
    PointId c = static_cast<PointId>(2 * ((i + 1) % n)), d = c + 1;
    if (i + 1 == n) std::swap(c, d);  // the half twist
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({b, c, d});
  }
  return m;
}

/// Every kind of defect in one mesh, in separate components.
Mesh defects() {
  Mesh m = test::torus_grid(24, 12);
  m = test::concatenate(m, test::square_grid(10, 10), {6, 0, 0});
  Mesh cones = test::octahedron();  // two octahedra sharing a vertex: a non-manifold vertex
  Mesh other = test::octahedron();
  const auto shared = static_cast<PointId>(0);
  const auto base = static_cast<PointId>(cones.vertices.size());
  for (const Vec3& v : other.vertices) cones.vertices.push_back(v + Vec3{0, 0, 2});
  for (Triangle t : other.triangles) {
    for (PointId& v : t) v = v == 0 ? shared : v + base;
    cones.triangles.push_back(t);
  }
  m = test::concatenate(m, cones, {0, 6, 0});
  m = test::concatenate(m, moebius(40), {-6, 0, 0});
  Mesh fin = test::square_grid(3, 3);  // a third triangle on one edge: a non-manifold edge
  fin.vertices.push_back({0.5, 0.5, 1});
  fin.triangles.push_back({fin.triangles[0][0], fin.triangles[0][1], static_cast<PointId>(fin.vertices.size() - 1)});
  fin.triangles.push_back({fin.triangles[0][1], fin.triangles[0][0], static_cast<PointId>(fin.vertices.size() - 1)});
  fin.triangles.push_back(fin.triangles[1]);                        // a duplicate
  fin.triangles.push_back({fin.triangles[2][0], fin.triangles[2][0], fin.triangles[2][1]});  // a degenerate one
  m = test::concatenate(m, fin, {0, -6, 0});
  test::flip_triangle(m, 5);  // inconsistent edges on the torus
  m.vertices.push_back({9, 9, 9});  // unreferenced
  return m;
}

TEST(StreamedInspect, EveryFigureEqualsTheInMemoryInspectionOnMeshesWithDefects) {
  test::TempDir dir("streamed_inspect");
  for (const auto& [name, mesh] : std::vector<std::pair<std::string, Mesh>>{
           {"defects", defects()}, {"torus", test::torus_grid(60, 30)}, {"moebius", moebius(64)}}) {
    SCOPED_TRACE(name);
    const auto file = dir / (name + ".ply");
    write_mesh(file, mesh);
    const Mesh read = read_mesh(file);
    std::vector<Vec3> points;  // half of the vertices (as written: exact) and as many others
    for (std::size_t v = 0; v < mesh.vertices.size(); v += 2) points.push_back(mesh.origin + mesh.vertices[v]);
    for (std::size_t v = 1; v < mesh.vertices.size(); v += 2) points.push_back(mesh.origin + mesh.vertices[v] + Vec3{1e-3, 0, 0});
    InspectOptions options;
    options.input_points = &points;
    const Inspection in_memory = inspect_mesh(read, options);
    const Inspection stream = streamed(file, dir, 4096, &points);  // runs of ~100 records: many spill
    expect_same(in_memory, stream);
    ASSERT_TRUE(stream.used_input_fraction && in_memory.used_input_fraction);
    EXPECT_DOUBLE_EQ(*stream.used_input_fraction, *in_memory.used_input_fraction);
  }
  // The defects are there to be found.
  const Inspection d = inspect_mesh(read_mesh(dir / "defects.ply"));
  EXPECT_GT(d.topology.nonmanifold_edges, 0u);
  EXPECT_GT(d.topology.nonmanifold_vertices, 0u);
  EXPECT_GT(d.topology.inconsistent_edges, 0u);
  EXPECT_EQ(d.topology.duplicate_triangles, 2u);  // a copied triangle, and the two fins
  EXPECT_EQ(d.topology.degenerate_triangles, 1u);
  EXPECT_GE(d.topology.components, 5u);
  EXPECT_EQ(d.topology.vertices, d.topology.referenced_vertices + 2);  // the far one, the second cone's own apex
  bool non_orientable = false;
  for (const ComponentSummary& c : d.components) non_orientable = non_orientable || !c.orientable;
  EXPECT_TRUE(non_orientable) << "the Moebius strip";
}

TEST(StreamedInspect, ATilesetJoinsAtItsGridPointsAsReadTilesetWeldsThem) {
  test::TempDir dir("streamed_inspect_tiles");
  Mesh mesh = test::torus_grid(120, 60);
  for (Vec3& v : mesh.vertices) v += Vec3{4.5e5, 5.4e6, 120};  // UTM-sized
  OutputParams params;
  params.tile_max_faces = 2000;
  const TilesetStats stats = write_tileset(dir / "tiles", mesh, params);
  ASSERT_GE(stats.tiles, 6u);
  const Inspection in_memory = inspect_mesh(read_tileset(dir / "tiles"));
  const Inspection stream = streamed(dir / "tiles", dir, 1 << 14);
  expect_same(in_memory, stream);
  EXPECT_EQ(stream.topology.boundary_edges, 0u);
  ASSERT_EQ(stream.components.size(), 1u);
  EXPECT_EQ(stream.components[0].genus, 1);
}

TEST(StreamedInspect, DistancesAgreeWithTheInMemoryOnes) {
  test::TempDir dir("streamed_inspect_distances");
  const Mesh mesh = test::torus_grid(200, 100, 2.0, 0.5);
  write_mesh(dir / "t.ply", mesh);
  const std::vector<Vec3> truth = test::torus(50000, 2.0, 0.5, 3);
  InspectFileOptions o;
  o.reference = dir / "truth.xyz";
  test::write_xyz(o.reference, truth);
  o.samples = 50000;
  o.mode = InspectFileOptions::Mode::in_memory;
  const Inspection a = inspect_file(dir / "t.ply", o);
  o.mode = InspectFileOptions::Mode::streamed;
  o.memory_budget = 1 << 20;  // batches of the smallest size: the reference's distances are minima over many
  const Inspection b = inspect_file(dir / "t.ply", o);
  ASSERT_TRUE(a.distances && b.distances);
  EXPECT_NEAR(b.distances->chamfer_l1, a.distances->chamfer_l1, 0.05 * a.distances->chamfer_l1);
  EXPECT_NEAR(b.distances->hausdorff, a.distances->hausdorff, 0.1 * a.distances->hausdorff);
  EXPECT_NEAR(b.distances->f_score_05, a.distances->f_score_05, 0.01);
  expect_same(a, b);
}

}  // namespace
}  // namespace crust
