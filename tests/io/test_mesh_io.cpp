// write_mesh / read_mesh round trips, AtomicOutput, and what a failed write leaves behind.
#include <gtest/gtest.h>

#include <cstring>

#include <cstdint>
#include <string>
#include <vector>

#include "crust/util/atomic_file.hpp"
#include "crust/io/mesh_io.hpp"
#include "io_test_support.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::error_message;
using test::io::write_file;
using Strings = std::vector<std::string>;
using Triangles = std::vector<Triangle>;

/// A tetrahedron far from the origin, with coordinates that need all 53 bits.
Mesh far_tetrahedron() {
  Mesh mesh;
  mesh.origin = {6000000.0, -3500000.25, 1234.5};
  mesh.vertices = {{0.1, 0.2, 0.3},
                   {-12.345678901234567, 0, 1e-7},
                   {3.3333333333333335, 7, -0.1},
                   {0, 0, 8.875}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  mesh.vertex_input_index = {10, 11, 12, 13};
  return mesh;
}

std::vector<Vec3> absolute(const Mesh& mesh) {
  std::vector<Vec3> points;
  for (const Vec3& v : mesh.vertices) points.push_back(mesh.origin + v);
  return points;
}

class MeshRoundTrip : public ::testing::TestWithParam<std::string> {
 protected:
  TempDir dir_{"io"};
};

INSTANTIATE_TEST_SUITE_P(Formats, MeshRoundTrip, ::testing::Values(".ply", ".off", ".obj", ".PLY"));

TEST_P(MeshRoundTrip, CoordinatesAndTrianglesAreIdentical) {
  const Mesh mesh = far_tetrahedron();
  const auto path = dir_ / ("mesh" + GetParam());
  write_mesh(path, mesh);
  const Mesh back = read_mesh(path);

  EXPECT_EQ(absolute(back), absolute(mesh));
  EXPECT_EQ(back.triangles, mesh.triangles);
  EXPECT_TRUE(back.vertex_input_index.empty());
  Bounds bounds;
  for (const Vec3& p : absolute(mesh)) bounds.extend(p);
  EXPECT_EQ(back.origin, bounds.centre());
  EXPECT_EQ(test::io::entries(dir_.path()), Strings{path.filename().string()});
}

TEST_P(MeshRoundTrip, EmptyMesh) {
  const auto path = dir_ / ("empty" + GetParam());
  write_mesh(path, Mesh{});
  const Mesh back = read_mesh(path);
  EXPECT_TRUE(back.vertices.empty());
  EXPECT_TRUE(back.triangles.empty());
  EXPECT_EQ(back.origin, Vec3{});
}

TEST(MeshWriter, PlyIsBinaryLittleEndianWithDoubleCoordinates) {
  TempDir dir("io");
  const Mesh mesh = far_tetrahedron();
  write_mesh(dir / "m.ply", mesh);
  const std::string bytes = test::io::read_file(dir / "m.ply");
  ASSERT_TRUE(bytes.starts_with("ply\nformat binary_little_endian 1.0\n"));
  const std::string tail =
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty uint input_index\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t header_end = bytes.find(tail);
  ASSERT_NE(header_end, std::string::npos);
  const std::size_t data = header_end + tail.size();
  EXPECT_EQ(bytes.size(), data + 4 * (3 * 8 + 4) + 4 * (1 + 3 * 4));
  for (std::uint32_t v = 0; v < 4; ++v) {  // the input index after each vertex's coordinates
    std::uint32_t index = 0;
    std::memcpy(&index, bytes.data() + data + v * 28 + 24, 4);
    EXPECT_EQ(index, mesh.vertex_input_index[v]);
  }
  const Mesh back = read_mesh(dir / "m.ply");  // readers step over the extra property
  EXPECT_EQ(back.vertices.size(), 4u);

  OutputParams plain;
  plain.input_index = false;
  write_mesh(dir / "plain.ply", mesh, plain);
  const std::string plain_bytes = test::io::read_file(dir / "plain.ply");
  EXPECT_EQ(plain_bytes.find("input_index"), std::string::npos);
  EXPECT_EQ(plain_bytes.size(), bytes.size() - 4 * 4 - std::string("property uint input_index\n").size());
}

/// Shortest round-trip form (std::to_chars), so 6000000 may come out as 6e+06.
TEST(MeshWriter, OffIsAsciiWithRoundTripDigits) {
  TempDir dir("io");
  Mesh mesh;
  mesh.origin = {6000000, 0, 0};
  mesh.vertices = {{0.1, 1.0 / 3.0, -2}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  write_mesh(dir / "m.off", mesh);
  EXPECT_EQ(test::io::read_file(dir / "m.off"),
            "OFF\n3 1 0\n6000000.1 0.3333333333333333 -2\n6000001 0 0\n6e+06 1 0\n3 0 1 2\n");
}

TEST(MeshWriter, UnknownExtensionThrowsAndWritesNothing) {
  TempDir dir("io");
  const std::string message = error_message([&] { write_mesh(dir / "m.stl", far_tetrahedron()); });
  EXPECT_TRUE(
      test::io::contains(message, "unsupported output format '.stl' (supported: .ply, .off, .obj, .drc)"));
  EXPECT_TRUE(test::io::entries(dir.path()).empty());
}

TEST(MeshWriter, KnowsItsFormats) {
  EXPECT_TRUE(is_supported_mesh_format("a.ply"));
  EXPECT_TRUE(is_supported_mesh_format("dir/b.OFF"));
  EXPECT_TRUE(is_supported_mesh_format("c.drc"));
  EXPECT_TRUE(is_supported_mesh_format("c.obj"));
  EXPECT_FALSE(is_supported_mesh_format("c.stl"));
  EXPECT_FALSE(is_supported_mesh_format("ply"));
}

TEST(MeshWriter, MissingDirectoryThrowsAndLeavesNothing) {
  TempDir dir("io");
  const auto target = dir / "no_such_dir" / "m.ply";
  const std::string message =
      error_message([&] { write_mesh(target, far_tetrahedron()); }, Error::Kind::resource);
  EXPECT_TRUE(test::io::contains(message, target.string()));
  EXPECT_TRUE(test::io::entries(dir.path()).empty());
}

TEST(MeshWriter, FailedRenameRemovesTheTemporary) {
  TempDir dir("io");
  std::filesystem::create_directories(dir / "m.off" / "occupied");  // the target is a directory
  const std::string message =
      error_message([&] { write_mesh(dir / "m.off", far_tetrahedron()); }, Error::Kind::resource);
  EXPECT_TRUE(test::io::contains(message, "m.off"));
  EXPECT_EQ(test::io::entries(dir.path()), Strings{"m.off"});
}

TEST(MeshWriter, TriangleIndexOutOfRangeIsRejectedBeforeWriting) {
  TempDir dir("io");
  Mesh mesh = far_tetrahedron();
  mesh.triangles.push_back({0, 1, 4});
  error_message([&] { write_mesh(dir / "m.ply", mesh); }, Error::Kind::geometry);
  EXPECT_TRUE(test::io::entries(dir.path()).empty());
}

TEST(MeshWriter, ReplacesAnExistingFile) {
  TempDir dir("io");
  write_file(dir / "m.off", "old contents");
  write_mesh(dir / "m.off", far_tetrahedron());
  EXPECT_EQ(absolute(read_mesh(dir / "m.off")), absolute(far_tetrahedron()));
  EXPECT_EQ(test::io::entries(dir.path()), Strings{"m.off"});
}

TEST(MeshReader, PolygonsAreFanTriangulated) {
  TempDir dir("io");
  write_file(dir / "p.ply",
             "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
             "property float z\nelement face 2\nproperty uchar flags\n"
             "property list uchar uint vertex_index\nproperty float quality\nend_header\n"
             "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n2 2 0\n"
             "7 4 0 1 2 3 0.5\n0 5 1 4 5 2 3 1.0\n");
  EXPECT_EQ(read_mesh(dir / "p.ply").triangles,
            (Triangles{{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}, {1, 2, 3}}));
  write_file(dir / "p.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 2\n5 0 1 2 3 4 255 0 0\n");
  const Mesh off = read_mesh(dir / "p.off");
  EXPECT_EQ(off.triangles, (Triangles{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
  EXPECT_EQ(off.origin, (Vec3{1, 1, 1}));
  EXPECT_EQ(off.vertices[4], (Vec3{1, 1, 1}));
}

TEST(MeshReader, ReadsBinaryFacesAfterOtherElements) {
  TempDir dir("io");
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement edge 1\nproperty int a\nproperty int b\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (double v : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0})
    test::io::append_binary(bytes, v, true);
  test::io::append_binary(bytes, std::int32_t{0}, true);
  test::io::append_binary(bytes, std::int32_t{1}, true);
  test::io::append_binary(bytes, std::uint8_t{3}, true);
  for (std::int32_t i : {2, 1, 0}) test::io::append_binary(bytes, i, true);
  write_file(dir / "b.ply", bytes);
  const Mesh mesh = read_mesh(dir / "b.ply");
  EXPECT_EQ(mesh.triangles, (Triangles{{2, 1, 0}}));
  EXPECT_EQ(mesh.origin, (Vec3{0.5, 1, 0}));
}

TEST(MeshReader, Errors) {
  TempDir dir("io");
  write_file(dir / "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_TRUE(test::io::contains(error_message([&] { read_mesh(dir / "range.off"); }),
                                 "line 6: vertex index 3 out of range (3 vertices)"));
  write_file(
      dir / "range.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n3 0 0 -1\n");
  EXPECT_TRUE(
      test::io::contains(error_message([&] { read_mesh(dir / "range.ply"); }), "out of range"));
  write_file(dir / "short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_TRUE(test::io::contains(error_message([&] { read_mesh(dir / "short.off"); }),
                                 "truncated: expected 2 faces, file ends in face 1"));
  write_file(dir / "m.stl", "solid m\n");
  EXPECT_TRUE(test::io::contains(error_message([&] { read_mesh(dir / "m.stl"); }), "'.stl'"));
}

TEST(MeshReader, CgalDemoMesh) {
  const auto path = test::cgal_data_file("data/meshes/bunny00.off");
  if (!path) GTEST_SKIP() << "the CGAL demo data are not available";
  const Mesh mesh = read_mesh(*path);
  EXPECT_EQ(mesh.vertices.size(), 37706u);
  EXPECT_EQ(mesh.triangles.size(), 75408u);
}

TEST(AtomicOutput, TemporaryBesideTargetIsRemovedWithoutCommit) {
  TempDir dir("io");
  {
    AtomicOutput out(dir / "result.ply");
    EXPECT_EQ(out.target(), dir / "result.ply");
    EXPECT_EQ(out.temp_path().parent_path(), dir.path());
    EXPECT_TRUE(out.temp_path().filename().string().starts_with(".result.ply.tmp-"));
    AtomicOutput other(dir / "result.ply");
    EXPECT_NE(other.temp_path(), out.temp_path());
    write_file(out.temp_path(), "partial");
    EXPECT_EQ(test::io::entries(dir.path()).size(), 2u) << "each temporary exists from the start";
  }
  EXPECT_TRUE(test::io::entries(dir.path()).empty());
}

TEST(AtomicOutput, CommitMovesTheTemporaryOntoTheTarget) {
  TempDir dir("io");
  {
    AtomicOutput out(dir / "result.txt");
    write_file(out.temp_path(), "complete");
    out.commit();
  }
  EXPECT_EQ(test::io::entries(dir.path()), Strings{"result.txt"});
  EXPECT_EQ(test::io::read_file(dir / "result.txt"), "complete");
}

TEST(AtomicOutput, AnUnwritableTargetFailsAtConstructionBeforeAnyWork) {
  TempDir dir("io");
  const std::string message =
      error_message([&] { AtomicOutput out(dir / "missing" / "never_written.txt"); }, Error::Kind::resource);
  EXPECT_TRUE(test::io::contains(message, "never_written.txt: cannot write the output here"));
  std::filesystem::create_directory(dir / "is_a_directory");
  const std::string is_dir =
      error_message([&] { AtomicOutput out(dir / "is_a_directory"); }, Error::Kind::resource);
  EXPECT_TRUE(test::io::contains(is_dir, "is a directory"));
  EXPECT_EQ(test::io::entries(dir.path()).size(), 1u) << "only the directory";
}

}  // namespace
}  // namespace crust
