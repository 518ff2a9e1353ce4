// read_points on .las: hand-built LAS 1.2 and 1.4 files, errors, .laz, CGAL's urban.las.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sstream>

#include "crust/io/point_io.hpp"
#include "io_test_support.hpp"
#include "support/las_file.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::contains;
using test::io::error_message;
using test::io::write_file;

using test::LasSpec;
using Record = test::LasRecord;

const std::vector<Record> kRecords{{0, 0, 0}, {1234, -5678, 91011}, {-2147483647, 2147483647, -1}};

PointCloud read_spec(const TempDir& dir, const LasSpec& spec, const std::string& name = "p.las") {
  write_file(dir / name, test::las_bytes(spec));
  return read_points(dir / name);
}

void expect_cloud(const PointCloud& cloud, const LasSpec& spec) {
  EXPECT_EQ(cloud.positions, test::las_positions(spec));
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

TEST(LasReader, Las14CountsThatDisagreeWarnWithBothNumbers) {
  // issue 36: a legacy count of 2,000, a 64-bit count of 1,000 and 2,000 records dropped the
  // trailing 1,000 without a word
  TempDir dir("las");
  std::vector<Record> records;
  for (int i = 0; i < 2000; ++i) records.push_back({i, 2 * i, 3 * i});
  LasSpec spec{.minor = 4, .format = 6, .record_length = 36, .records = records, .legacy_count = 2000,
               .count64 = 1000};
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log)));
  const PointCloud cloud = read_spec(dir, spec);
  spdlog::set_default_logger(previous);
  EXPECT_EQ(cloud.positions.size(), 1000u) << "the 64-bit count is the LAS 1.4 one";
  for (const char* part : {"legacy count says 2000", "the 64-bit count 1000", "the file holds 2000 records",
                           "1000 records after them are left out"})
    EXPECT_TRUE(contains(log.str(), part)) << part << "\n" << log.str();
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
  std::string bytes = test::las_bytes(spec);
  bytes.resize(bytes.size() - 1);
  write_file(dir / "t.las", bytes);
  std::string msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "t.las"));
  EXPECT_TRUE(contains(msg, "truncated: header announces 3 points, file holds 2 at byte offset 227"));

  LasSpec big{.minor = 4, .format = 6, .record_length = 30, .records = kRecords,
              .count64 = 5'000'000'000ull};
  write_file(dir / "t.las", test::las_bytes(big));
  msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "header announces 5000000000 points, file holds 3 at byte offset 375"));

  write_file(dir / "t.las", test::las_bytes(spec).substr(0, 100));
  msg = error_message([&] { read_points(dir / "t.las"); });
  EXPECT_TRUE(contains(msg, "truncated"));
}

/// The message of reading `spec` as p.las, which must fail.
std::string las_error(const LasSpec& spec) {
  TempDir dir("las");
  return error_message([&] { read_spec(dir, spec); });
}

TEST(LasReader, VersionOutside10To14NamesTheField) {
  for (const auto& [major, minor] : std::vector<std::pair<int, int>>{{1, 5}, {2, 0}, {0, 9}}) {
    const std::string msg = las_error(LasSpec{.major = major, .minor = minor, .records = kRecords});
    EXPECT_TRUE(contains(msg, "p.las"));
    EXPECT_TRUE(contains(msg, "field 'version' (" + std::to_string(major) + "." + std::to_string(minor) +
                                  "): supported versions are 1.0-1.4"));
  }
  for (int minor = 0; minor <= 4; ++minor) {  // every supported version reads
    TempDir dir("las");
    LasSpec spec{.minor = minor, .records = kRecords};
    expect_cloud(read_spec(dir, spec), spec);
  }
}

TEST(LasReader, PointDataOffsetInsideTheHeaderNamesTheField) {
  const std::string msg = las_error(LasSpec{.records = kRecords, .point_offset = 100});
  EXPECT_TRUE(contains(msg, "p.las"));
  EXPECT_TRUE(contains(msg, "field 'offset to point data' (100): inside the 227-byte public header"));
}

TEST(LasReader, ZeroOrNonFiniteScaleAndNonFiniteOffsetNameTheField) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    Vec3 scale, offset;
    std::string field;
  };
  for (const Case& c : {Case{{0.01, 0, 0.01}, {0, 0, 0}, "field 'Y scale factor' (0)"},
                        Case{{inf, 0.01, 0.01}, {0, 0, 0}, "field 'X scale factor' (inf)"},
                        Case{{0.01, 0.01, nan}, {0, 0, 0}, "field 'Z scale factor' (nan)"},
                        Case{{0.01, 0.01, 0.01}, {0, -inf, 0}, "field 'Y offset' (-inf)"}}) {
    const std::string msg = las_error(LasSpec{.records = kRecords, .scale = c.scale, .offset = c.offset});
    EXPECT_TRUE(contains(msg, "p.las"));
    EXPECT_TRUE(contains(msg, c.field));
  }
}

TEST(LasReader, HeaderSizeBelowTheVersionsMinimumNamesTheField) {
  LasSpec spec{.minor = 4, .format = 6, .record_length = 30, .records = kRecords};
  std::string bytes = test::las_bytes(spec);
  bytes[94] = static_cast<char>(227 & 0xff);  // a 1.4 header claiming the 1.2 size
  bytes[95] = 0;
  TempDir dir("las");
  write_file(dir / "h.las", bytes);
  const std::string msg = error_message([&] { read_points(dir / "h.las"); });
  EXPECT_TRUE(contains(msg, "h.las"));
  EXPECT_TRUE(contains(msg, "field 'header size' (227): LAS 1.4 needs at least 375 bytes"));
}

TEST(LasReader, LazIsRejected) {
  TempDir dir("las");
  write_file(dir / "p.laz", test::las_bytes(LasSpec{.records = kRecords}));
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
