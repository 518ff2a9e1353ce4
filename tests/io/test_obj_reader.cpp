// The OBJ reader behind read_mesh and read_points.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "io_test_support.hpp"
#include "support/cli.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::write_file;
using Triangles = std::vector<Triangle>;

constexpr const char* kQuadAndTriangle =
    "# a quad and a triangle\n"
    "mtllib scene.mtl\n"
    "o thing\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n"
    "vt 0 0\nvn 0 0 1\n"
    "usemtl red\ns off\n"
    "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
    "v 0 0 1\n"
    "f -1//1 1//1 2//1  # negative: the last vertex read\n";

TEST(ObjReader, FacesWithTextureAndNormalIndicesAndNegativeIndices) {
  const TempDir dir("obj");
  write_file(dir / "mesh.obj", kQuadAndTriangle);
  const Mesh mesh = read_mesh(dir / "mesh.obj");
  ASSERT_EQ(mesh.vertices.size(), 5u);
  EXPECT_EQ(mesh.origin + mesh.vertices[4], (Vec3{0, 0, 1}));
  EXPECT_EQ(mesh.triangles, (Triangles{{0, 1, 2}, {0, 2, 3}, {4, 0, 1}}));
}

TEST(ObjReader, PointsAreTheVertices) {
  const TempDir dir("obj");
  write_file(dir / "mesh.OBJ", kQuadAndTriangle);
  const PointCloud cloud = read_points(dir / "mesh.OBJ");
  ASSERT_EQ(cloud.positions.size(), 5u);
  EXPECT_EQ(cloud.positions[2], (Vec3{1, 1, 0}));
}

TEST(ObjReader, BadFilesNameTheProblem) {
  const TempDir dir("obj");
  const auto message = [&](const std::string& text) {
    write_file(dir / "bad.obj", text);
    return test::io::error_message([&] { read_mesh(dir / "bad.obj"); });
  };
  EXPECT_NE(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").find("out of range"), std::string::npos);
  EXPECT_NE(message("v 0 0 0\nv 1 0 0\nf 1 -3 2\n").find("line 3"), std::string::npos);
  EXPECT_NE(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").find("at least 3"), std::string::npos);
  EXPECT_NE(message("v 0 zero 0\n").find("'zero' is not a number"), std::string::npos);
  EXPECT_NE(message("v 0 0 0\nf 0 1 1\n").find("bad vertex index '0'"), std::string::npos);
}

TEST(ObjReader, AFileWithoutVerticesIsAnEmptyMesh) {
  test::TempDir dir("obj");
  test::write_text(dir / "empty.obj", "# nothing\n");
  EXPECT_TRUE(read_mesh(dir / "empty.obj").vertices.empty());
}

}  // namespace
}  // namespace crust
