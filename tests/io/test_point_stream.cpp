// PointStream: batches over files bigger than a batch, file indices, non-finite records,
// the binary fixed-record path with mixed types, and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "crust/io/point_io.hpp"
#include "crust/io/point_stream.hpp"
#include "io/io_test_support.hpp"
#include "support/las_file.hpp"

namespace crust {
namespace {

using test::io::append_binary;
using test::io::contains;
using test::io::error_message;
using test::io::write_file;

struct Collected {
  std::vector<Vec3> positions;
  std::vector<std::uint64_t> index;
  std::vector<std::size_t> batch_sizes;
};

Collected collect(PointStream& stream) {
  Collected c;
  stream.scan([&](const PointBatch& b) {
    EXPECT_EQ(b.positions.size(), b.input_index.size());
    c.positions.insert(c.positions.end(), b.positions.begin(), b.positions.end());
    c.index.insert(c.index.end(), b.input_index.begin(), b.input_index.end());
    c.batch_sizes.push_back(b.positions.size());
  });
  return c;
}

/// Reference points with coordinates exact in every type used below: x double far from the
/// origin, y float, z int.
std::vector<Vec3> reference_points(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(-100000, 100000);
  std::vector<Vec3> p(n);
  for (auto& v : p) v = {6.5e6 + u(rng) * 1e-3, static_cast<float>(u(rng) * 0.25), static_cast<double>(u(rng))};
  return p;
}

/// Binary PLY: uchar flags, double x, float y, int z, float nx — big or little endian.
std::string mixed_ply(const std::vector<Vec3>& pts, bool big) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment mixed types\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty uchar flags\nproperty double x\nproperty float y\nproperty int z\n"
                  "property float nx\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    append_binary(s, static_cast<std::uint8_t>(i & 0xff), big);
    append_binary(s, pts[i].x, big);
    append_binary(s, static_cast<float>(pts[i].y), big);
    append_binary(s, static_cast<std::int32_t>(pts[i].z), big);
    append_binary(s, 0.5f, big);
  }
  return s;
}

class StreamEndian : public ::testing::TestWithParam<bool> {};

TEST_P(StreamEndian, BinaryPlyInBatchesEqualsTheReference) {
  test::TempDir dir("stream_ply");
  const std::size_t n = 2 * PointStream::kBatchSize + 1234;
  const std::vector<Vec3> pts = reference_points(n);
  write_file(dir / "m.ply", mixed_ply(pts, GetParam()));
  PointStream stream(dir / "m.ply");
  const Collected a = collect(stream);
  ASSERT_EQ(a.positions.size(), n);
  EXPECT_EQ(a.batch_sizes, (std::vector<std::size_t>{PointStream::kBatchSize, PointStream::kBatchSize, 1234}));
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(a.positions[i], pts[i]) << i;
    ASSERT_EQ(a.index[i], i);
  }
  EXPECT_EQ(stream.points_in_file(), n);
  EXPECT_EQ(stream.dropped_nonfinite(), 0u);
  const Collected b = collect(stream);  // a second pass gives the same
  EXPECT_EQ(b.positions, a.positions);
  EXPECT_EQ(b.index, a.index);
}

INSTANTIATE_TEST_SUITE_P(Endianness, StreamEndian, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "big" : "little"; });

TEST(PointStream, NonFiniteRecordsAreDroppedAcrossBatchesKeepingFileIndices) {
  test::TempDir dir("stream_nan");
  const std::size_t n = PointStream::kBatchSize + 500;
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::vector<std::size_t> bad{0, 17, PointStream::kBatchSize - 1, PointStream::kBatchSize, n - 1};
  for (std::size_t i = 0; i < n; ++i) {
    const bool is_bad = std::find(bad.begin(), bad.end(), i) != bad.end();
    const float x = is_bad ? (i % 2 ? std::numeric_limits<float>::infinity() : std::nanf("")) : static_cast<float>(i);
    append_binary(s, x, false);
    append_binary(s, 1.0f, false);
    append_binary(s, -2.0f, false);
  }
  write_file(dir / "nan.ply", s);
  PointStream stream(dir / "nan.ply");
  const Collected c = collect(stream);
  EXPECT_EQ(stream.points_in_file(), n);
  EXPECT_EQ(stream.dropped_nonfinite(), bad.size());
  ASSERT_EQ(c.positions.size(), n - bad.size());
  for (std::size_t k = 0; k < c.positions.size(); ++k) {
    EXPECT_EQ(c.positions[k].x, static_cast<double>(c.index[k]));  // x holds the file index
    EXPECT_EQ(std::find(bad.begin(), bad.end(), c.index[k]), bad.end());
  }
  const PointCloud cloud = read_points(dir / "nan.ply");  // read_points is one such pass
  EXPECT_EQ(cloud.input_index, c.index);
  EXPECT_EQ(cloud.dropped_nonfinite, bad.size());
}

TEST(PointStream, LargeCrlfTextWithExtraColumnsInBatches) {
  test::TempDir dir("stream_text");
  const std::size_t n = PointStream::kBatchSize + 77;
  const std::vector<Vec3> pts = reference_points(n);
  std::string s = "# x y z intensity\r\n";
  char line[128];
  for (const Vec3& p : pts) {
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,42\r\n", p.x, p.y, p.z);
    s += line;
  }
  write_file(dir / "p.csv", s);
  PointStream stream(dir / "p.csv");
  const Collected c = collect(stream);
  ASSERT_EQ(c.positions.size(), n);
  EXPECT_EQ(c.batch_sizes.size(), 2u);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(c.positions[i], pts[i]) << i;
}

TEST(PointStream, TruncatedBinaryNamesTheFileTheVertexAndTheByteOffset) {
  test::TempDir dir("stream_trunc");
  std::string s = mixed_ply(reference_points(1000), false);
  s.resize(s.size() - 30);  // the last vertex records are cut
  write_file(dir / "cut.ply", s);
  PointStream stream(dir / "cut.ply");
  const std::string msg = error_message([&] { collect(stream); });
  EXPECT_TRUE(contains(msg, (dir / "cut.ply").string()));
  EXPECT_TRUE(contains(msg, "truncated"));
  EXPECT_TRUE(contains(msg, "byte offset"));
  EXPECT_TRUE(contains(msg, "vertex 998"));
}

TEST(PointStream, OpeningChecksTheExtensionAndTheFile) {
  test::TempDir dir("stream_open");
  EXPECT_TRUE(contains(error_message([&] { PointStream s(dir / "x.laz"); }), "LAZ"));
  EXPECT_TRUE(contains(error_message([&] { PointStream s(dir / "x.e57"); }), "unsupported extension '.e57'"));
  EXPECT_TRUE(contains(error_message([&] { PointStream s(dir / "missing.ply"); }), "cannot open"));
  write_file(dir / "empty.xyz", "");
  EXPECT_TRUE(contains(error_message([&] { PointStream s(dir / "empty.xyz"); }), "file is empty"));
}

TEST(PointCountEstimate, HeadersGiveTheirCountsAndTextItsLinesWithoutReadingThePoints) {
  test::TempDir dir("estimate");
  const std::size_t n = 5000;
  write_file(dir / "m.ply", mixed_ply(reference_points(n), false));
  EXPECT_EQ(estimated_point_count(dir / "m.ply"), n);
  test::LasSpec las;
  for (std::int32_t i = 0; i < 777; ++i) las.records.push_back({i, 2 * i, 3 * i});
  write_file(dir / "m.las", test::las_bytes(las));
  EXPECT_EQ(estimated_point_count(dir / "m.las"), 777u);
  // A text file beyond the sampled MiB: lines of varying length, the estimate within 2%.
  std::string text;
  std::mt19937 random(5);
  std::uniform_real_distribution<double> coordinate(-1000, 1000);
  const std::size_t lines = 150000;
  for (std::size_t i = 0; i < lines; ++i)
    text += std::to_string(coordinate(random)) + " " + std::to_string(coordinate(random) / 7) + " " +
            std::to_string(coordinate(random) * 3) + "\n";
  ASSERT_GT(text.size(), std::size_t{2} << 20);
  write_file(dir / "m.xyz", text);
  const auto estimate = static_cast<double>(estimated_point_count(dir / "m.xyz"));
  EXPECT_NEAR(estimate, static_cast<double>(lines), 0.02 * lines);
  // A small one is counted exactly, a last line without its newline too.
  write_file(dir / "s.xyz", "1 2 3\n4 5 6\n7 8 9");
  EXPECT_EQ(estimated_point_count(dir / "s.xyz"), 3u);
  // What cannot be read is 0 here (its reader names the problem later).
  EXPECT_EQ(estimated_point_count(dir / "missing.ply"), 0u);
  write_file(dir / "bad.ply", "not a ply\n");
  EXPECT_EQ(estimated_point_count(dir / "bad.ply"), 0u);
}

}  // namespace
}  // namespace crust
