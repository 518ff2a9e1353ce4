// read_points on .las: hand-built LAS 1.2 and 1.4 files, errors, .laz, CGAL's urban.las.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "crust/point_io.hpp"
#include "io_test_support.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::append_binary;
using test::io::contains;
using test::io::error_message;
using test::io::write_file;

struct Record {
  std::int32_t x, y, z;
};

/// Builds a LAS file: a 1.2 (227 bytes) or 1.4 (375 bytes) public header, then the records.
struct LasSpec {
  int minor = 2;
  unsigned format = 0;
  std::size_t record_length = 20;
  std::vector<Record> records;
  std::uint32_t legacy_count = kNone;  // kNone: records.size() (0 for 1.4)
  std::uint64_t count64 = kNone;       // kNone: records.size()
  Vec3 scale{0.001, 0.001, 0.001};
  Vec3 offset{500000, 5000000, 0};
  std::string signature = "LASF";
};

template <class T>
void put(std::string& bytes, std::size_t pos, T v) {
  std::string tmp;
  append_binary(tmp, v, false);
  bytes.replace(pos, tmp.size(), tmp);
}

std::string las_bytes(const LasSpec& s) {
  const std::size_t header = s.minor >= 4 ? 375 : 227;
  std::string b(header, '\0');
  b.replace(0, 4, s.signature);
  put<std::uint8_t>(b, 24, 1);
  put<std::uint8_t>(b, 25, static_cast<std::uint8_t>(s.minor));
  put<std::uint16_t>(b, 94, static_cast<std::uint16_t>(header));
  put<std::uint32_t>(b, 96, static_cast<std::uint32_t>(header));
  put<std::uint8_t>(b, 104, static_cast<std::uint8_t>(s.format));
  put<std::uint16_t>(b, 105, static_cast<std::uint16_t>(s.record_length));
  const auto n = static_cast<std::uint32_t>(s.records.size());
  put<std::uint32_t>(b, 107, s.legacy_count != kNone ? s.legacy_count : (s.minor >= 4 ? 0 : n));
  for (int i = 0; i < 3; ++i) {
    put<double>(b, 131 + 8 * static_cast<std::size_t>(i), s.scale[i]);
    put<double>(b, 155 + 8 * static_cast<std::size_t>(i), s.offset[i]);
  }
  if (s.minor >= 4) put<std::uint64_t>(b, 247, s.count64 != kNone ? s.count64 : n);
  for (const Record& r : s.records) {
    std::string rec(s.record_length, '\x5a');  // attributes and extra bytes: filler
    put(rec, 0, r.x);
    put(rec, 4, r.y);
    put(rec, 8, r.z);
    b += rec;
  }
  return b;
}

const std::vector<Record> kRecords{{0, 0, 0}, {1234, -5678, 91011}, {-2147483647, 2147483647, -1}};

std::vector<Vec3> expected(const LasSpec& s) {
  std::vector<Vec3> out;
  for (const Record& r : s.records) {
    out.push_back({r.x * s.scale.x + s.offset.x, r.y * s.scale.y + s.offset.y,
                   r.z * s.scale.z + s.offset.z});
  }
  return out;
}

PointCloud read_spec(const TempDir& dir, const LasSpec& spec, const std::string& name = "p.las") {
  write_file(dir / name, las_bytes(spec));
  return read_points(dir / name);
}

void expect_cloud(const PointCloud& cloud, const LasSpec& spec) {
  EXPECT_EQ(cloud.positions, expected(spec));
  EXPECT_EQ(cloud.points_in_file, spec.records.size());
  EXPECT_EQ(cloud.dropped_nonfinite, 0u);
  ASSERT_EQ(cloud.input_index.size(), spec.records.size());
  for (std::size_t i = 0; i < cloud.input_index.size(); ++i) EXPECT_EQ(cloud.input_index[i], i);
}

TEST(LasReader, Las12FormatsWithExtraBytes) {
  TempDir dir("las");
  for (const auto& [format, length] : std::vector<std::pair<unsigned, std::size_t>>{
           {0, 20}, {0, 27}, {1, 28}, {1, 40}, {3, 34}, {3, 35}}) {
    LasSpec spec{.format = format, .record_length = length, .records = kRecords};
    SCOPED_TRACE(testing::Message() << "format " << format << " length " << length);
    expect_cloud(read_spec(dir, spec), spec);
  }
}

TEST(LasReader, ExactCoordinatesWithLargeOffset) {
  TempDir dir("las");
  LasSpec spec{.format = 1, .record_length = 28, .records = {{123456, 654321, 2500}}};
  const PointCloud cloud = read_spec(dir, spec, "UPPER.LAS");
  ASSERT_EQ(cloud.positions.size(), 1u);
  EXPECT_EQ(cloud.positions[0], (Vec3{123456 * 0.001 + 500000, 654321 * 0.001 + 5000000,
                                      2500 * 0.001}));
  EXPECT_NEAR(cloud.positions[0].x, 500123.456, 1e-9);
  EXPECT_NEAR(cloud.positions[0].y, 5000654.321, 1e-9);
  EXPECT_NEAR(cloud.positions[0].z, 2.5, 1e-12);
}

TEST(LasReader, Las14Uses64BitCount) {
  TempDir dir("las");
  LasSpec spec{.minor = 4, .format = 6, .record_length = 36, .records = kRecords};
  expect_cloud(read_spec(dir, spec), spec);
  // The 64-bit count wins over a (stale) legacy count.
  spec.legacy_count = 1;
  expect_cloud(read_spec(dir, spec), spec);
  // Format byte with the compression bits (6, 7) set: only the low 6 bits count.
  spec.format = 6 | 0x40;
  expect_cloud(read_spec(dir, spec), spec);
}

TEST(LasReader, EmptyPointData) {
  TempDir dir("las");
  LasSpec spec;
  expect_cloud(read_spec(dir, spec), spec);
}

TEST(LasReader, BadSignature) {
  TempDir dir("las");
  LasSpec spec{.records = kRecords, .signature = "LASG"};
  const std::string msg = error_message([&] { read_spec(dir, spec); });
  EXPECT_TRUE(contains(msg, "p.las"));
  EXPECT_TRUE(contains(msg, "not a LAS file"));
}

TEST(LasReader, UnsupportedFormat) {
  TempDir dir("las");
  LasSpec spec{.format = 11, .record_length = 80, .records = kRecords};
  const std::string msg = error_message([&] { read_spec(dir, spec); });
  EXPECT_TRUE(contains(msg, "p.las"));
  EXPECT_TRUE(contains(msg, "unsupported LAS point data record format 11"));
}

TEST(LasReader, RecordLengthBelowFormatMinimum) {
  TempDir dir("las");
  const std::array<std::size_t, 11> minimum{20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  for (unsigned format = 0; format < minimum.size(); ++format) {
    LasSpec spec{.minor = format >= 6 ? 4 : 2, .format = format,
                 .record_length = minimum[format] - 1, .records = kRecords};
    const std::string msg = error_message([&] { read_spec(dir, spec); });
    EXPECT_TRUE(contains(msg, "p.las"));
    EXPECT_TRUE(contains(msg, "record length " + std::to_string(minimum[format] - 1) +
                                  " is smaller than the " + std::to_string(minimum[format])));
    spec.record_length = minimum[format];
    expect_cloud(read_spec(dir, spec), spec);
  }
}

TEST(LasReader, TruncatedPointData) {
  TempDir dir("las");
  LasSpec spec{.format = 0, .record_length = 20, .records = kRecords};
  std::string bytes = las_bytes(spec);
  bytes.resize(bytes.size() - 1);
  write_file(dir / "t.las", bytes);
  std::string msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "t.las"));
  EXPECT_TRUE(contains(msg, "truncated: header announces 3 points, file holds 2 at byte offset 227"));

  LasSpec big{.minor = 4, .format = 6, .record_length = 30, .records = kRecords,
              .count64 = 5'000'000'000ull};
  write_file(dir / "t.las", las_bytes(big));
  msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "header announces 5000000000 points, file holds 3 at byte offset 375"));

  write_file(dir / "t.las", las_bytes(spec).substr(0, 100));
  msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "truncated"));
}

TEST(LasReader, LazIsRejected) {
  TempDir dir("las");
  write_file(dir / "p.laz", las_bytes(LasSpec{.records = kRecords}));
  const std::string msg = error_message([&] { read_points(dir / "p.laz"); });
  EXPECT_TRUE(contains(msg, "p.laz"));
  EXPECT_TRUE(contains(msg, "LAZ (compressed LAS) is not supported: decompress it to .las first"));
}

double header_double(const std::string& bytes, std::size_t pos) {
  double v;
  std::memcpy(&v, bytes.data() + pos, sizeof v);
  return v;
}

TEST(LasReader, CgalUrbanLas) {
  const std::string archive = "/usr/share/doc/libcgal-demo/examples.tar.gz";
  const std::string member = "examples/Point_set_processing_3/data/urban.las";
  TempDir dir("las-urban");
  const std::string command = "tar xzf '" + archive + "' -C '" + dir.path().string() + "' '" +
                              member + "' 2>/dev/null";
  if (!std::filesystem::exists(archive) || std::system(command.c_str()) != 0 ||
      !std::filesystem::exists(dir / member)) {
    GTEST_SKIP() << member << " not available in " << archive;
  }
  const std::string bytes = test::io::read_file(dir / member);
  ASSERT_GE(bytes.size(), 227u);
  std::uint32_t legacy = 0;
  std::memcpy(&legacy, bytes.data() + 107, sizeof legacy);
  const PointCloud cloud = read_points(dir / member);
  EXPECT_EQ(cloud.points_in_file, legacy);
  EXPECT_EQ(cloud.points_in_file, 13511u);
  EXPECT_EQ(cloud.positions.size(), 13511u);
  EXPECT_EQ(cloud.dropped_nonfinite, 0u);
  const Vec3 max{header_double(bytes, 179), header_double(bytes, 195), header_double(bytes, 211)};
  const Vec3 min{header_double(bytes, 187), header_double(bytes, 203), header_double(bytes, 219)};
  const double tol = 1e-6 * (1 + norm(max - min));  // header bounds are rounded by writers
  for (const Vec3& p : cloud.positions) {
    ASSERT_TRUE(is_finite(p)) << p.x;
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(p[i], min[i] - tol) << "axis " << i;
      ASSERT_LE(p[i], max[i] + tol) << "axis " << i;
    }
  }
}

}  // namespace
}  // namespace crust
