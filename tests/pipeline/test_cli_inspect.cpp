// End-to-end tests of `crust inspect`: the text and JSON output, references, exit statuses.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/meshes.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

using test::run_cli;
using test::write_text;

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

struct Files {
  test::TempDir dir{"cli-inspect"};
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

TEST(CliInspect, TextReportsTopologyAndGenus) {
  const Files files;
  write_mesh(files.path("torus.ply"), test::torus_grid(8, 6));
  const auto r = run_cli({"inspect", files.path("torus.ply")});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* s : {"vertices               48", "faces                  96", "boundary edges         0",
                        "components             1", "genus 1", "orientation            consistent"})
    EXPECT_TRUE(has(r.out, s)) << s << "\n" << r.out;
}

TEST(CliInspect, JsonWithPointsAndAMeshReference) {
  const Files files;
  const Mesh mesh = test::torus_grid(12, 8);
  write_mesh(files.path("torus.off"), mesh);
  test::write_xyz(files.path("points.xyz"), mesh.vertices);
  const auto r = run_cli({"inspect", files.path("torus.off"), "--ref", files.path("torus.off"), "--points",
                          files.path("points.xyz"), "--json", "--samples", "5000", "--seed", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(r.out.substr(r.out.size() - 2), "}\n");
  for (const char* key : {"\"vertices\": 96", "\"faces\": 192", "\"non_manifold_edges\": 0", "\"boundary_loops\": 0",
                          "\"components\": 1", "\"euler_characteristic\": 0", "\"genus\": 1",
                          "\"orientation_consistent\": true", "\"used_input_fraction\": 1", "\"chamfer_l1\": ",
                          "\"hausdorff\": ", "\"f_score@0.5%\": 1", "\"f_score@1%\": 1", "\"samples\": 5000"})
    EXPECT_TRUE(has(r.out, key)) << key << "\n" << r.out;
}

TEST(CliInspect, PointsOnAQuantizedDracoMeshAreMatchedWithinItsStep) {
  const Files files;
  const std::vector<Vec3> points = test::sphere_uniform(3000, 1.0, {12.5, -3.0, 7.25}, 41);
  test::write_xyz(files.path("sphere.xyz"), points);
  const auto made = run_cli({"reconstruct", files.path("sphere.xyz"), files.path("sphere.drc")});
  ASSERT_EQ(made.status, 0) << made.err;
  EXPECT_GT(mesh_position_step(files.path("sphere.drc")), 0.0) << "positions are quantized";
  EXPECT_EQ(mesh_position_step(files.path("sphere.xyz")), 0.0);
  const auto r = run_cli({"inspect", files.path("sphere.drc"), "--points", files.path("sphere.xyz"), "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"used_input_fraction\": 1")) << "every point is a vertex, on the .drc's grid\n" << r.out;
  // A point moved by much more than the step is not a vertex any more.
  std::vector<Vec3> moved = points;
  for (std::size_t i = 0; i < moved.size(); i += 2) moved[i].x += 0.01;
  test::write_xyz(files.path("moved.xyz"), moved);
  const auto m = run_cli({"inspect", files.path("sphere.drc"), "--points", files.path("moved.xyz"), "--json"});
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_TRUE(has(m.out, "\"used_input_fraction\": 0.5")) << m.out;
}

TEST(CliInspect, PointReferenceAndObjMesh) {
  const Files files;
  write_text(files.path("tetra.obj"),
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1/1 2/2 4/4\nf -4//1 -1//1 -2//1\nf 2 3 4\n");
  test::write_xyz(files.path("ref.xyz"), test::sphere_fibonacci(500, 0.5));
  const auto r = run_cli({"inspect", files.path("tetra.obj"), "--ref", files.path("ref.xyz")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "faces                  4")) << r.out;
  EXPECT_TRUE(has(r.out, "genus 0")) << r.out;
  EXPECT_TRUE(has(r.out, "chamfer-L1")) << r.out;
  EXPECT_TRUE(has(r.out, "(200000 samples)")) << r.out;
}

TEST(CliInspect, PlyWithoutFacesIsAPointReference) {
  const Files files;
  const Mesh mesh = test::octahedron();
  Mesh points_only = mesh;
  points_only.triangles.clear();
  write_mesh(files.path("mesh.ply"), mesh);
  write_mesh(files.path("points.ply"), points_only);
  const auto r = run_cli({"inspect", files.path("mesh.ply"), "--ref", files.path("points.ply"), "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"samples\": 200000")) << r.out;
  EXPECT_TRUE(has(r.out, "\"ref_bbox_diag\": ")) << r.out;
}

TEST(CliInspect, BadFilesExitOne) {
  const Files files;
  write_text(files.path("broken.off"), "OFF\n4 1 0\n0 0 0\n1 0 0\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", files.path("missing.ply")},
        std::vector<std::string>{"inspect", files.path("broken.off")},
        std::vector<std::string>{"inspect", files.path("broken.off") + ".xyz"}}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.status, 1) << args[1] << "\n" << r.err;
    EXPECT_TRUE(has(r.err, " error ")) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  write_mesh(files.path("tetra.off"), test::tetrahedron());
  const auto bad_ref = run_cli({"inspect", files.path("tetra.off"), "--ref", files.path("broken.off")});
  EXPECT_EQ(bad_ref.status, 1) << bad_ref.err;
  EXPECT_TRUE(has(bad_ref.err, "broken.off")) << bad_ref.err;
}

TEST(CliInspect, AnUnusableReferenceIsNamedInTheError) {
  const Files files;
  write_mesh(files.path("tetra.off"), test::tetrahedron());
  write_text(files.path("empty.off"), "OFF\n0 0 0\n");  // valid, but nothing to measure against
  const auto r = run_cli({"inspect", files.path("tetra.off"), "--ref", files.path("empty.off")});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, files.path("empty.off"))) << r.err;
  EXPECT_TRUE(has(r.err, files.path("tetra.off"))) << r.err;
  EXPECT_TRUE(has(r.err, "empty or zero-size bounding box")) << r.err;
}

TEST(CliInspect, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli({"inspect"}).status, 2);
  EXPECT_EQ(run_cli({"inspect", "mesh.ply", "--samples", "0"}).status, 2);
  EXPECT_EQ(run_cli({"inspect", "mesh.ply", "--bogus"}).status, 2);
}

}  // namespace
}  // namespace crust

namespace crust {
namespace {

/// A binary little-endian PLY of float vertices and one uchar-count face list.
std::string binary_ply(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces) {
  std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices.size()) +
                      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put = [&](const auto& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
  for (const Vec3& p : vertices) {
    put(static_cast<float>(p.x)), put(static_cast<float>(p.y)), put(static_cast<float>(p.z));
  }
  for (const auto& f : faces) {
    put(static_cast<unsigned char>(f.size()));
    for (const int i : f) put(i);
  }
  return bytes;
}

TEST(CliInspect, StreamedRejectsWhatInMemoryRejects) {
  // issue 36: the streamed inspection accepted 2-vertex faces and NaN vertices
  const Files files;
  const std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  write_text(files.path("two.ply"), binary_ply(v, {{0, 1, 2}, {0, 1}}));
  std::vector<Vec3> nan = v;
  nan[3].x = std::numeric_limits<double>::quiet_NaN();
  write_text(files.path("nan.ply"), binary_ply(nan, {{0, 1, 2}, {0, 2, 3}}));
  for (const std::string mode : {"--streamed", "--json"}) {
    const auto two = run_cli({"inspect", files.path("two.ply"), mode});
    EXPECT_EQ(two.status, 1) << mode << two.err;
    EXPECT_TRUE(has(two.err, "face 1 has 2 vertices (at least 3 needed)")) << mode << two.err;
    const auto bad = run_cli({"inspect", files.path("nan.ply"), mode});
    EXPECT_EQ(bad.status, 1) << mode << bad.err;
    EXPECT_TRUE(has(bad.err, "vertex 3 is not finite")) << mode << bad.err;
  }
}

}  // namespace
}  // namespace crust
