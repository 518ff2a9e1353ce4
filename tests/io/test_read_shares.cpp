// PointStream::scan_share: the shares of a file, in part order, are its whole scan (the same
// points, file indices and counts) for every format and any number of parts; a text file is
// cut at line starts, and its errors name the line a whole scan names; a file that cannot be
// cut is part 0's whole.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "crust/io/point_stream.hpp"
#include "io/io_test_support.hpp"
#include "support/las_file.hpp"

namespace crust {
namespace {

using test::io::append_binary;
using test::io::contains;
using test::io::error_message;
using test::io::write_file;

struct Scanned {
  std::vector<Vec3> positions;
  std::vector<std::uint64_t> index;
  std::uint64_t records = 0, dropped = 0;
};

void append(Scanned& s, const PointBatch& b) {
  s.positions.insert(s.positions.end(), b.positions.begin(), b.positions.end());
  s.index.insert(s.index.end(), b.input_index.begin(), b.input_index.end());
}

Scanned whole(const std::filesystem::path& file) {
  PointStream stream(file);
  Scanned s;
  stream.scan([&](const PointBatch& b) { append(s, b); });
  s.records = stream.points_in_file();
  s.dropped = stream.dropped_nonfinite();
  return s;
}

/// The shares one after another, each counted from the records of those before it (as the
/// ranks do with an exclusive prefix sum); `share_points` gets each share's point count.
Scanned in_shares(const std::filesystem::path& file, std::size_t parts, std::vector<std::size_t>* share_points = nullptr) {
  PointStream stream(file);
  Scanned s;
  for (std::size_t part = 0; part < parts; ++part) {
    const std::size_t before = s.positions.size();
    stream.scan_share(ReadShare{part, parts}, s.records, [&](const PointBatch& b) { append(s, b); });
    s.records += stream.points_in_file();
    s.dropped += stream.dropped_nonfinite();
    if (share_points) share_points->push_back(s.positions.size() - before);
  }
  return s;
}

void expect_same(const Scanned& a, const Scanned& b, const std::string& what) {
  EXPECT_EQ(a.records, b.records) << what;
  EXPECT_EQ(a.dropped, b.dropped) << what;
  ASSERT_EQ(a.positions.size(), b.positions.size()) << what;
  EXPECT_EQ(a.index, b.index) << what;
  for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << what << " " << i;
}

std::vector<Vec3> points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(-100000, 100000);
  std::vector<Vec3> p(n);
  for (auto& v : p) v = {6.5e6 + u(rng) * 1e-3, u(rng) * 0.25, static_cast<double>(u(rng))};
  return p;
}

/// Binary PLY: a fixed-size 'camera' element first, then vertices with extra properties, some
/// of them non-finite, then faces.
std::string binary_ply(const std::vector<Vec3>& pts, bool big) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement camera 3\nproperty float view\nproperty int id\nelement vertex " +
                  std::to_string(pts.size()) +
                  "\nproperty uchar flags\nproperty double x\nproperty float y\nproperty double z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int c = 0; c < 3; ++c) append_binary(s, 1.5f, big), append_binary(s, c, big);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    append_binary(s, static_cast<std::uint8_t>(i), big);
    append_binary(s, i % 97 == 5 ? std::numeric_limits<double>::quiet_NaN() : pts[i].x, big);
    append_binary(s, static_cast<float>(pts[i].y), big);
    append_binary(s, pts[i].z, big);
  }
  append_binary(s, static_cast<std::uint8_t>(3), big);
  for (int v = 0; v < 3; ++v) append_binary(s, v, big);
  return s;
}

/// ASCII PLY: an element before the vertices, blank lines and CRLF among the vertex lines,
/// faces after them.
std::string ascii_ply(const std::vector<Vec3>& pts) {
  std::string s = "ply\nformat ascii 1.0\nelement camera 2\nproperty float view\nelement vertex " +
                  std::to_string(pts.size()) + "\nproperty double x\nproperty double y\nproperty double z\n"
                  "property uchar flags\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                  "1.5\n\n2.5\n";
  char line[160];
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i % 70 == 3) s += "  \n";
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g 7%s", pts[i].x, pts[i].y, pts[i].z, i % 2 ? "\r\n" : "\n");
    s += line;
  }
  return s + "3 0 1 2\n";
}

/// Text with what text files hold: comments, blank lines, CRLF, extra columns, a
/// non-finite value, a byte order mark, and no line end at the end.
std::string messy_text(const std::vector<Vec3>& pts) {
  std::string s = "\xEF\xBB\xBF# x y z i\r\n\r\n";
  char line[160];
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i % 50 == 7) s += "// a comment\n   \n";
    if (i % 301 == 3) {
      s += "nan 1 2\n";
      continue;
    }
    std::snprintf(line, sizeof line, "%.17g %.17g,%.17g 42%s", pts[i].x, pts[i].y, pts[i].z,
                  i % 2 ? "\r\n" : "\n");
    s += line;
  }
  if (!s.empty() && s.back() == '\n') s.pop_back();
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

/// Exactly one of `parts` shares fails, with `expected` (the whole scan's message).
void expect_one_share_fails(PointStream& stream, std::size_t parts, const std::string& expected) {
  std::size_t failing = 0;
  for (std::size_t part = 0; part < parts; ++part) {
    try {
      stream.scan_share(ReadShare{part, parts}, 0, [](const PointBatch&) {});
    } catch (const Error& e) {
      ++failing;
      EXPECT_EQ(std::string(e.what()), expected) << parts;
    }
  }
  EXPECT_EQ(failing, 1u) << parts;
}

TEST(ReadShares, EveryFormatInAnyNumberOfSharesIsTheWholeScan) {
  test::TempDir dir("read_shares");
  const std::vector<Vec3> pts = points(PointStream::kBatchSize + 4321, 3);
  write_file(dir / "little.ply", binary_ply(pts, false));
  write_file(dir / "big.ply", binary_ply(pts, true));
  write_file(dir / "messy.xyz", messy_text(pts));
  // A comment longer than a share before the count line: a share starts at that line.
  std::string pts_file = "#" + std::string(5000, '=') + "\n\n1000\n";
  for (std::size_t i = 0; i < 1000; ++i) pts_file += std::to_string(pts[i].x) + " 1 " + std::to_string(i) + "\n";
  write_file(dir / "counted.pts", pts_file);
  test::LasSpec las;
  for (int i = 0; i < 5000; ++i) las.records.push_back({i * 7, -i * 3, i % 101});
  write_file(dir / "scan.las", test::las_bytes(las));
  write_file(dir / "ascii.ply", ascii_ply(points(3000, 6)));
  std::string off = "OFF\n200 0 0\n";
  for (int i = 0; i < 200; ++i) off += std::to_string(i) + " 2 3\n";
  write_file(dir / "cloud.off", off);
  for (const char* name : {"little.ply", "big.ply", "messy.xyz", "counted.pts", "scan.las", "ascii.ply", "cloud.off"}) {
    const Scanned reference = whole(dir / name);
    ASSERT_GT(reference.positions.size(), 0u) << name;
    for (const std::size_t parts : {1, 2, 3, 5, 8, 64})
      expect_same(in_shares(dir / name, parts), reference, std::string(name) + " in " + std::to_string(parts));
  }
  EXPECT_GT(whole(dir / "little.ply").dropped, 0u);
  EXPECT_GT(whole(dir / "messy.xyz").dropped, 0u);
}

TEST(ReadShares, CutFormatsAreSharedEvenlyAndTheOthersArePartZerosWhole) {
  test::TempDir dir("read_shares_even");
  const std::vector<Vec3> pts = points(30000, 4);
  write_file(dir / "p.ply", binary_ply(pts, false));
  write_file(dir / "p.xyz", messy_text(pts));
  write_file(dir / "ascii.ply", ascii_ply(pts));
  std::string off = "OFF\n300 0 0\n";
  for (int i = 0; i < 300; ++i) off += std::to_string(i) + " 2 3\n";
  write_file(dir / "p.off", off);
  for (const char* name : {"p.ply", "p.xyz", "ascii.ply"}) {
    std::vector<std::size_t> share;
    in_shares(dir / name, 4, &share);
    ASSERT_EQ(share.size(), 4u);
    for (const std::size_t n : share) {
      EXPECT_GT(n, 30000 / 4 * 9 / 10) << name;
      EXPECT_LT(n, 30000 / 4 * 11 / 10) << name;
    }
  }
  std::vector<std::size_t> share;
  in_shares(dir / "p.off", 3, &share);
  EXPECT_EQ(share, (std::vector<std::size_t>{300, 0, 0}));
}

TEST(ReadShares, AnErrorInAShareNamesTheLineAWholeScanNames) {
  test::TempDir dir("read_shares_error");
  std::string s;
  for (int i = 0; i < 20000; ++i) s += i == 15321 ? "1 2 oops\n" : (i % 9 == 0 ? "# note\n" : "1 2 3\n");
  write_file(dir / "bad.xyz", s);
  PointStream stream(dir / "bad.xyz");
  const std::string expected = error_message([&] { stream.scan([](const PointBatch&) {}); });
  ASSERT_TRUE(contains(expected, "line 15322")) << expected;
  for (const std::size_t parts : {2, 3, 7}) expect_one_share_fails(stream, parts, expected);
}

TEST(ReadShares, AnErrorInAnAsciiPlyShareNamesTheLineAndTheVertexAWholeScanNames) {
  test::TempDir dir("read_shares_ascii_error");
  std::string bad = ascii_ply(points(5000, 8));
  const std::size_t at = bad.find('\n', bad.size() * 3 / 4);
  bad.insert(at + 1, "1 2 oops 7\n");  // one more vertex line than declared: the rest shift
  write_file(dir / "bad.ply", bad);
  PointStream stream(dir / "bad.ply");
  const std::string expected = error_message([&] { stream.scan([](const PointBatch&) {}); });
  ASSERT_TRUE(contains(expected, "bad number")) << expected;
  for (const std::size_t parts : {2, 3, 5}) expect_one_share_fails(stream, parts, expected);
}

TEST(ReadShares, ATruncatedBinaryFileIsPartZerosWholeWithItsError) {
  test::TempDir dir("read_shares_cut");
  std::string s = binary_ply(points(2000, 5), false);
  s.resize(s.size() - 100);
  write_file(dir / "cut.ply", s);
  PointStream stream(dir / "cut.ply");
  const std::string expected = error_message([&] { stream.scan([](const PointBatch&) {}); });
  EXPECT_TRUE(contains(expected, "truncated")) << expected;
  EXPECT_EQ(error_message([&] { stream.scan_share(ReadShare{0, 3}, 0, [](const PointBatch&) {}); }), expected);
  for (const std::size_t part : {1, 2}) {
    std::size_t seen = 0;
    stream.scan_share(ReadShare{part, 3}, 0, [&](const PointBatch& b) { seen += b.positions.size(); });
    EXPECT_EQ(seen, 0u);
  }
}

TEST(ReadShares, APtsCountLineIsHandedOnByTheShareHoldingIt) {
  // The whole file's count is the shares' records summed: the share with the count line
  // hands it on (the grid over the ranks compares and warns), a whole read warns itself.
  test::TempDir dir("read_shares_count");
  std::string pts_file = "# a scan\n\n1000\n";
  for (int i = 0; i < 1200; ++i) pts_file += std::to_string(i) + " 1 2\n";
  write_file(dir / "miscounted.pts", pts_file);
  PointStream stream(dir / "miscounted.pts");
  stream.scan([](const PointBatch&) {});
  EXPECT_FALSE(stream.announced_count().has_value()) << "a whole read warns itself";
  for (const std::size_t parts : {2, 3, 7}) {
    std::size_t holding = 0;
    std::uint64_t records = 0;
    for (std::size_t part = 0; part < parts; ++part) {
      stream.scan_share(ReadShare{part, parts}, 0, [](const PointBatch&) {});
      records += stream.points_in_file();
      if (!stream.announced_count()) continue;
      ++holding;
      EXPECT_EQ(*stream.announced_count(), 1000u) << parts;
    }
    EXPECT_EQ(holding, 1u) << parts;
    EXPECT_EQ(records, 1200u) << parts;
  }
}

}  // namespace
}  // namespace crust
