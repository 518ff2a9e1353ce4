// Draco (.drc) output and input: round trips within the quantization error, connectivity up
// to the encoder's vertex reordering, compression options, normals and corrupt files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "io/file_buffer.hpp"
#include "io/readers.hpp"
#include "io_test_support.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::error_message;
using Triangles = std::vector<Triangle>;

std::vector<Vec3> absolute(const Mesh& mesh) {
  std::vector<Vec3> points;
  for (const Vec3& v : mesh.vertices) points.push_back(mesh.origin + v);
  return points;
}

/// The 2000-vertex torus (50 x 40 grid, tube radius 5), far from the coordinate origin.
Mesh far_torus(Vec3 origin = {500000, -20000, 300}) {
  Mesh mesh = test::torus_grid(50, 40, 20.0, 5.0);
  mesh.origin = origin;
  return mesh;
}

/// Worst per-coordinate error Draco may make: the quantization step over the largest extent
/// of the bounding box, plus two float32 ulps at the largest coordinate magnitude (rounding
/// to float before encoding and after dequantization).
double error_bound(const Mesh& mesh, int bits) {
  Bounds bounds;
  for (const Vec3& p : absolute(mesh)) bounds.extend(p);
  const Vec3 size = bounds.max - bounds.min;
  const double extent = std::max({size.x, size.y, size.z});
  double magnitude = 0;
  for (int i = 0; i < 3; ++i) {
    magnitude = std::max({magnitude, std::abs(bounds.min[i]), std::abs(bounds.max[i])});
  }
  const float f = static_cast<float>(magnitude);
  const double ulp = std::nextafter(f, std::numeric_limits<float>::infinity()) - f;
  return extent / std::ldexp(1.0, bits) + 2 * ulp;
}

double max_coordinate_difference(const Vec3& a, const Vec3& b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

/// For each decoded vertex the original within `tolerance` (there must be exactly one);
/// fails the test when a vertex has none or several, or two share one.
std::vector<PointId> match_vertices(const Mesh& original, const Mesh& decoded, double tolerance) {
  const std::vector<Vec3> from = absolute(original);
  std::vector<PointId> match;
  std::vector<bool> used(from.size(), false);
  for (const Vec3& p : absolute(decoded)) {
    std::size_t found = from.size(), candidates = 0;
    for (std::size_t i = 0; i < from.size(); ++i) {
      if (max_coordinate_difference(p, from[i]) <= tolerance) {
        found = i;
        ++candidates;
      }
    }
    EXPECT_EQ(candidates, 1u) << "decoded vertex " << match.size() << " at " << p.x << " " << p.y
                              << " " << p.z;
    if (found == from.size()) return {};
    EXPECT_FALSE(used[found]) << "original vertex " << found << " matched twice";
    used[found] = true;
    match.push_back(static_cast<PointId>(found));
  }
  return match;
}

/// Each face rotated so that its smallest index comes first (orientation kept), sorted.
Triangles canonical_faces(Triangles faces) {
  for (Triangle& t : faces) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

/// Checks that `decoded` is `original` up to vertex order and quantization; returns the
/// largest coordinate error.
double expect_same_mesh(const Mesh& original, const Mesh& decoded, int bits) {
  const double tolerance = error_bound(original, bits);
  EXPECT_EQ(decoded.vertices.size(), original.vertices.size());
  EXPECT_EQ(decoded.triangles.size(), original.triangles.size());
  const std::vector<PointId> match = match_vertices(original, decoded, tolerance);
  if (match.size() != decoded.vertices.size()) {
    ADD_FAILURE() << "vertices could not be matched within " << tolerance;
    return std::numeric_limits<double>::infinity();
  }
  double worst = 0;
  const std::vector<Vec3> from = absolute(original), to = absolute(decoded);
  for (std::size_t i = 0; i < to.size(); ++i) {
    worst = std::max(worst, max_coordinate_difference(to[i], from[match[i]]));
  }
  Triangles mapped = decoded.triangles;
  for (Triangle& t : mapped) {
    for (PointId& v : t) v = match[v];
  }
  EXPECT_EQ(canonical_faces(mapped), canonical_faces(original.triangles));
  return worst;
}

Mesh round_trip(const std::filesystem::path& path, const Mesh& mesh,
                const OutputParams& params = {}) {
  write_mesh(path, mesh, params);
  return read_mesh(path);
}

class DracoTest : public ::testing::Test {
 protected:
  TempDir dir_{"draco"};
};

TEST_F(DracoTest, TetrahedronRoundTrip) {
  Mesh mesh = test::tetrahedron();
  mesh.origin = {-1000.5, 250, 12};
  const Mesh back = round_trip(dir_ / "tet.drc", mesh);
  expect_same_mesh(mesh, back, OutputParams{}.draco_position_bits);
  Bounds bounds;
  for (const Vec3& p : absolute(back)) bounds.extend(p);
  EXPECT_EQ(back.origin, bounds.centre());
  EXPECT_EQ(test::io::entries(dir_.path()), std::vector<std::string>{"tet.drc"});
}

TEST_F(DracoTest, FarTorusRoundTrip) {
  const Mesh mesh = far_torus();
  ASSERT_EQ(mesh.vertices.size(), 2000u);
  const Mesh back = round_trip(dir_ / "torus.drc", mesh);
  const double worst = expect_same_mesh(mesh, back, OutputParams{}.draco_position_bits);
  EXPECT_LE(worst, error_bound(mesh, OutputParams{}.draco_position_bits));
}

TEST_F(DracoTest, AScanWithUtmSizedCoordinatesKeepsItsPrecision) {
  // 6,000 km from the coordinate origin float32 keeps about 0.5 m: the positions are stored
  // relative to the mesh's origin, the offset as metadata, and read back exactly.
  const Mesh mesh = far_torus({6.4e6, 5.2e6, 300.0});
  const int bits = OutputParams{}.draco_position_bits;
  Bounds bounds;
  for (const Vec3& p : absolute(mesh)) bounds.extend(p);
  const Vec3 size = bounds.max - bounds.min;
  const double step = std::max({size.x, size.y, size.z}) / std::ldexp(1.0, bits);
  ASSERT_GT(error_bound(mesh, bits), 100 * step) << "absolute float32 would lose far more than a step";
  const Mesh back = round_trip(dir_ / "utm.drc", mesh);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  const std::vector<PointId> match = match_vertices(mesh, back, step);  // exactly one original each
  ASSERT_EQ(match.size(), back.vertices.size()) << "every decoded vertex within the quantization step of its point";
  Triangles mapped = back.triangles;
  for (Triangle& t : mapped)
    for (PointId& v : t) v = match[v];
  EXPECT_EQ(canonical_faces(mapped), canonical_faces(mesh.triangles));
  // A mesh near the coordinate origin keeps absolute positions (nothing for a viewer to undo).
  const Mesh near = far_torus({1.0, 2.0, 3.0});
  const Mesh near_back = round_trip(dir_ / "near.drc", near);
  EXPECT_LE(expect_same_mesh(near, near_back, bits), error_bound(near, bits));
}

TEST_F(DracoTest, AbsolutePositionsFarFromTheOriginAreRecentredToo) {
  // After the exact-position pass a mesh's vertices are absolute (origin zero): the offset
  // is then the vertices' own centre, not the zero origin (issue 36: 0.24 m off before).
  const Mesh relative = far_torus({512345.0, 5412345.0, 250.0});
  Mesh mesh = relative;
  mesh.vertices = absolute(relative);
  mesh.origin = {};
  const int bits = OutputParams{}.draco_position_bits;
  const Mesh back = round_trip(dir_ / "absolute.drc", mesh);
  EXPECT_GT(mesh_position_offset(dir_ / "absolute.drc").y, 5e6) << "stored relative to its centre";
  const double step = mesh_position_step(dir_ / "absolute.drc");
  ASSERT_GT(step, 0);
  EXPECT_LT(step, 0.01);
  const double ulp = std::nextafter(32.0f, 64.0f) - 32.0f;  // float32 at the torus's 25 units from its centre
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(back.triangles.size(), mesh.triangles.size());
  const std::vector<PointId> match = match_vertices(mesh, back, 0.5 * step + 2 * ulp);  // exactly one each
  EXPECT_EQ(match.size(), back.vertices.size()) << "half a step, not float32's 0.5 m";
  (void)bits;
}

TEST_F(DracoTest, AVertexEdgebreakerSplitsIsWeldedBackOnReading) {
  // Two closed tetrahedra sharing one vertex: a non-manifold vertex, which Edgebreaker
  // encodes as two points at one position.
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 5, 4}, {0, 4, 6}, {0, 6, 5}, {4, 5, 6}};
  const Mesh back = round_trip(dir_ / "bowtie.drc", mesh);
  EXPECT_EQ(back.vertices.size(), mesh.vertices.size()) << "the shared vertex is one vertex again";
  expect_same_mesh(mesh, back, OutputParams{}.draco_position_bits);
  EXPECT_EQ(read_points(dir_ / "bowtie.drc").positions.size(), 8u) << "as points, Draco's points as they are";
}

TEST_F(DracoTest, VerticesCloserThanTheQuantizationStepGetMoreBitsNotMerged) {
  // a vertex moved to 1e-5 of its neighbour, on a torus 50 units across: 14 bits (a step of
  // 0.003) would put both on one grid point and make their triangles degenerate
  Mesh mesh = test::torus_grid(50, 40, 20.0, 5.0);
  mesh.vertices[1] = mesh.vertices[0] + Vec3{1e-5, 0, 0};
  const Mesh back = round_trip(dir_ / "close.drc", mesh);
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size()) << "no two vertices welded";
  for (const Triangle& t : back.triangles) EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[2] != t[0]);
  EXPECT_GT(mesh_position_step(dir_ / "close.drc"), 0.0);
  EXPECT_LT(mesh_position_step(dir_ / "close.drc"), 1e-4) << "the bits were raised (0.003 at 14 bits)";
  // a mesh without such vertices keeps the configured bits
  write_mesh(dir_ / "torus.drc", test::torus_grid(50, 40, 20.0, 5.0));
  EXPECT_NEAR(mesh_position_step(dir_ / "torus.drc"), 50.0 / ((1 << OutputParams{}.draco_position_bits) - 1), 1e-4);
}

TEST_F(DracoTest, RecentredPositionsNameTheirOffset) {
  const Mesh mesh = far_torus();
  write_mesh(dir_ / "far.drc", mesh);
  const Vec3 offset = mesh_position_offset(dir_ / "far.drc");
  EXPECT_GT(norm(offset), 4e5) << "stored relative to its centre";
  EXPECT_LT(norm(offset - mesh.origin), 1.0);
  write_mesh(dir_ / "near.drc", test::tetrahedron());
  EXPECT_EQ(norm(mesh_position_offset(dir_ / "near.drc")), 0.0);
}

TEST_F(DracoTest, MoreBitsGiveSmallerErrors) {
  const Mesh mesh = far_torus({0, 0, 0});  // no float rounding at a large magnitude
  OutputParams coarse, fine;
  coarse.draco_position_bits = 14;
  fine.draco_position_bits = 20;
  const double coarse_error = expect_same_mesh(mesh, round_trip(dir_ / "14.drc", mesh, coarse), 14);
  const double fine_error = expect_same_mesh(mesh, round_trip(dir_ / "20.drc", mesh, fine), 20);
  EXPECT_LT(fine_error * 16, coarse_error);
  EXPECT_LE(fine_error, error_bound(mesh, 20));
}

TEST_F(DracoTest, CompressionLevels) {
  const Mesh mesh = far_torus();
  OutputParams fastest, smallest;
  fastest.draco_compression_level = 0;
  smallest.draco_compression_level = 10;
  expect_same_mesh(mesh, round_trip(dir_ / "0.drc", mesh, fastest), 14);
  expect_same_mesh(mesh, round_trip(dir_ / "10.drc", mesh, smallest), 14);
  EXPECT_LE(std::filesystem::file_size(dir_ / "10.drc"),
            std::filesystem::file_size(dir_ / "0.drc"));
}

TEST_F(DracoTest, NormalsAreStoredOnRequest) {
  const Mesh mesh = far_torus({0, 0, 0});
  OutputParams params;
  params.draco_normals = true;
  write_mesh(dir_ / "n.drc", mesh, params);
  write_mesh(dir_ / "plain.drc", mesh);
  const Mesh back = read_mesh(dir_ / "n.drc");
  expect_same_mesh(mesh, back, params.draco_position_bits);

  const io::FileBuffer file = io::load_file(dir_ / "n.drc");
  const std::vector<Vec3> normals = io::read_draco_normals("n.drc", file.view());
  ASSERT_EQ(normals.size(), back.vertices.size());
  const std::vector<Vec3> points = absolute(back);
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Vec3& p = points[i];
    const double ring = std::hypot(p.x, p.y);
    const Vec3 tube_centre{20 * p.x / ring, 20 * p.y / ring, 0};
    EXPECT_NEAR(norm(normals[i]), 1.0, 1e-2);
    EXPECT_GT(dot(normals[i], normalized(p - tube_centre)), 0.99) << "vertex " << i;
  }
  const io::FileBuffer plain = io::load_file(dir_ / "plain.drc");
  EXPECT_TRUE(io::read_draco_normals("plain.drc", plain.view()).empty());
}

TEST_F(DracoTest, ReadPointsTakesTheVertices) {
  const Mesh mesh = far_torus();
  write_mesh(dir_ / "torus.drc", mesh);
  const PointCloud cloud = read_points(dir_ / "torus.drc");
  ASSERT_EQ(cloud.positions.size(), mesh.vertices.size());
  Mesh as_mesh;
  as_mesh.vertices = cloud.positions;
  const double tolerance = error_bound(mesh, OutputParams{}.draco_position_bits);
  EXPECT_EQ(match_vertices(mesh, as_mesh, tolerance).size(), mesh.vertices.size());
}

TEST_F(DracoTest, EdgebreakerDropsDegenerateTrianglesLevelZeroKeepsThem) {
  Mesh mesh = far_torus();
  mesh.triangles.push_back({7, 7, 8});
  OutputParams sequential;
  sequential.draco_compression_level = 0;
  EXPECT_EQ(round_trip(dir_ / "7.drc", mesh).triangles.size(), mesh.triangles.size() - 1);
  EXPECT_EQ(round_trip(dir_ / "0.drc", mesh, sequential).triangles.size(), mesh.triangles.size());
}

TEST_F(DracoTest, VerticesWithoutTrianglesAreAPointCloud) {
  Mesh mesh = far_torus();
  mesh.triangles.clear();
  const Mesh back = round_trip(dir_ / "points.drc", mesh);
  EXPECT_TRUE(back.triangles.empty());
  EXPECT_EQ(match_vertices(mesh, back, error_bound(mesh, 14)).size(), mesh.vertices.size());

  const Mesh empty = round_trip(dir_ / "empty.drc", Mesh{});
  EXPECT_TRUE(empty.vertices.empty());
  EXPECT_TRUE(empty.triangles.empty());
}

TEST_F(DracoTest, CorruptFilesAreInputErrors) {
  std::mt19937 random(7);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(random());
  test::io::write_file(dir_ / "noise.drc", noise);
  std::string message = error_message([&] { read_mesh(dir_ / "noise.drc"); });
  EXPECT_TRUE(test::io::contains(message, "noise.drc"));
  EXPECT_TRUE(test::io::contains(message, "not a Draco mesh"));

  write_mesh(dir_ / "whole.drc", far_torus());
  const std::string bytes = test::io::read_file(dir_ / "whole.drc");
  test::io::write_file(dir_ / "truncated.drc", bytes.substr(0, bytes.size() / 2));
  message = error_message([&] { read_mesh(dir_ / "truncated.drc"); });
  EXPECT_TRUE(test::io::contains(message, "truncated.drc"));
  message = error_message([&] { read_points(dir_ / "truncated.drc"); });
  EXPECT_TRUE(test::io::contains(message, "truncated.drc"));
}

TEST_F(DracoTest, ALegacyKdTreePointCloudIsRefusedBeforeTheDecoderAllocates) {
  // found by fuzzing (tests/fuzz/corpus/draco/legacy_kdtree_asks_8GB.drc): 160 bytes of a
  // bitstream-2.1 kd-tree point cloud for which libdraco asks for 8 GB
  const std::filesystem::path seed =
      std::filesystem::path(CRUST_SOURCE_DIR) / "tests/fuzz/corpus/draco/legacy_kdtree_asks_8GB.drc";
  test::io::write_file(dir_ / "legacy.drc", test::io::read_file(seed));
  const std::string message = error_message([&] { read_points(dir_ / "legacy.drc"); });
  EXPECT_TRUE(test::io::contains(message, "legacy.drc: a Draco 2.1 kd-tree point cloud")) << message;
  // what today's encoder writes (2.3) is read
  Mesh cloud = test::tetrahedron();
  cloud.triangles.clear();
  write_mesh(dir_ / "points.drc", cloud);
  EXPECT_EQ(read_points(dir_ / "points.drc").positions.size(), 4u);
}

TEST_F(DracoTest, AHeaderClaimingMorePointsThanTheFileCanHoldAllocatesNothing) {
  // a real Draco point cloud (kd-tree) with its point count raised to 2^26 + 1: found by
  // fuzzing (tests/fuzz/corpus/draco/claims_67M_points.drc), the decoder took 1.5 GB for it
  const std::string seed =
      test::io::read_file(std::filesystem::path(CRUST_SOURCE_DIR) / "tests/fuzz/corpus/draco/claims_67M_points.drc");
  ASSERT_GT(seed.size(), 15u);
  test::io::write_file(dir_ / "claims.drc", seed);
  const std::string message = error_message([&] { read_points(dir_ / "claims.drc"); });
  EXPECT_TRUE(test::io::contains(message, "claims.drc")) << message;
  EXPECT_TRUE(test::io::contains(message, "the Draco header claims 67108865 points")) << message;
  // the same file with an honest count still decodes its points
  Mesh cloud;  // no triangles: a Draco point cloud
  cloud.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  write_mesh(dir_ / "cloud.drc", cloud);
  EXPECT_EQ(read_points(dir_ / "cloud.drc").positions.size(), 4u);
}

TEST_F(DracoTest, MissingDirectoryThrowsAndLeavesNothing) {
  const auto target = dir_ / "no_such_dir" / "m.drc";
  const std::string message =
      error_message([&] { write_mesh(target, far_torus()); }, Error::Kind::resource);
  EXPECT_TRUE(test::io::contains(message, target.string()));
  EXPECT_TRUE(test::io::entries(dir_.path()).empty());
}

TEST_F(DracoTest, ParametersOutOfRangeAreConfigErrors) {
  OutputParams params;
  params.draco_position_bits = 31;
  error_message([&] { write_mesh(dir_ / "m.drc", far_torus(), params); }, Error::Kind::config);
  params = {};
  params.draco_compression_level = 11;
  error_message([&] { write_mesh(dir_ / "m.drc", far_torus(), params); }, Error::Kind::config);
  EXPECT_TRUE(test::io::entries(dir_.path()).empty());
}

}  // namespace
}  // namespace crust
