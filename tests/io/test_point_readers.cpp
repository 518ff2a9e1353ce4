// read_points: PLY (ascii, binary LE/BE), text (.xyz .pts .txt .csv), OFF; errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "crust/io/point_io.hpp"
#include "io_test_support.hpp"

namespace crust {
namespace {

using test::TempDir;
using test::io::error_message;
using test::io::write_file;
using Points = std::vector<Vec3>;
using Indices = std::vector<std::uint64_t>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Builds a PLY file: header lines, then records written value by value.
class PlyBuilder {
 public:
  explicit PlyBuilder(std::string format) : format_(std::move(format)) {}

  PlyBuilder& line(const std::string& header_line) {
    header_ += header_line + "\n";
    return *this;
  }
  /// One value of PLY type `type` ("float", "uchar", ...).
  PlyBuilder& value(std::string_view type, double v) {
    if (format_ == "ascii") {
      std::array<char, 32> chars;
      const auto end = std::to_chars(chars.data(), chars.data() + chars.size(), v).ptr;
      body_.append(chars.data(), end);
      body_ += ' ';
      return *this;
    }
    const bool big = format_ == "binary_big_endian";
    if (type == "char") test::io::append_binary(body_, static_cast<std::int8_t>(v), big);
    if (type == "uchar") test::io::append_binary(body_, static_cast<std::uint8_t>(v), big);
    if (type == "short") test::io::append_binary(body_, static_cast<std::int16_t>(v), big);
    if (type == "ushort") test::io::append_binary(body_, static_cast<std::uint16_t>(v), big);
    if (type == "int") test::io::append_binary(body_, static_cast<std::int32_t>(v), big);
    if (type == "uint") test::io::append_binary(body_, static_cast<std::uint32_t>(v), big);
    if (type == "float") test::io::append_binary(body_, static_cast<float>(v), big);
    if (type == "double") test::io::append_binary(body_, v, big);
    return *this;
  }
  PlyBuilder& end_record() {
    if (format_ == "ascii") body_ += '\n';
    return *this;
  }
  std::string bytes() const {
    return "ply\nformat " + format_ + " 1.0\n" + header_ + "end_header\n" + body_;
  }
  std::size_t header_lines() const {
    return 3 + static_cast<std::size_t>(std::count(header_.begin(), header_.end(), '\n'));
  }

 private:
  std::string format_;
  std::string header_;
  std::string body_;
};

PlyBuilder xyz_float_ply(const std::string& format, const std::vector<Vec3>& points) {
  PlyBuilder ply(format);
  ply.line("element vertex " + std::to_string(points.size()))
      .line("property float x")
      .line("property float y")
      .line("property float z");
  for (const Vec3& p : points)
    ply.value("float", p.x).value("float", p.y).value("float", p.z).end_record();
  return ply;
}

class PlyFormats : public ::testing::TestWithParam<std::string> {
 protected:
  TempDir dir_{"io"};
};

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyFormats,
                         ::testing::Values("ascii", "binary_little_endian", "binary_big_endian"));

TEST_P(PlyFormats, ReadsFloatCoordinates) {
  const std::vector<Vec3> points{{0.5, -1.25, 3}, {1e-3, 2e5, -7.75}, {0, 0, 0}};
  write_file(dir_ / "p.ply", xyz_float_ply(GetParam(), points).bytes());
  const PointCloud cloud = read_points(dir_ / "p.ply");
  ASSERT_EQ(cloud.positions.size(), 3u);
  for (std::size_t i = 0; i < points.size(); ++i) {
    // The float nearest to each coordinate (through a volatile: GCC 12 at -O3 folds
    // double(float(x)) back to x here).
    volatile float fx = static_cast<float>(points[i].x), fy = static_cast<float>(points[i].y),
                   fz = static_cast<float>(points[i].z);
    const Vec3 expected{fx, fy, fz};
    EXPECT_EQ(cloud.positions[i], expected) << i;
  }
  EXPECT_EQ(cloud.input_index, (Indices{0, 1, 2}));
  EXPECT_EQ(cloud.points_in_file, 3u);
  EXPECT_EQ(cloud.dropped_nonfinite, 0u);
}

TEST_P(PlyFormats, ReadsDoubleCoordinatesExactly) {
  const Vec3 p{6000000.123456789, -4321987.0000001, 0.1};
  PlyBuilder ply(GetParam());
  ply.line("element vertex 1")
      .line("property double x")
      .line("property double y")
      .line("property double z");
  ply.value("double", p.x).value("double", p.y).value("double", p.z).end_record();
  write_file(dir_ / "d.ply", ply.bytes());
  const PointCloud cloud = read_points(dir_ / "d.ply");
  ASSERT_EQ(cloud.positions.size(), 1u);
  EXPECT_EQ(cloud.positions[0], p);
}

TEST_P(PlyFormats, ReadsIntegerCoordinatesOfAnyType) {
  PlyBuilder ply(GetParam());
  ply.line("element vertex 2")
      .line("property int32 x")
      .line("property short y")
      .line("property char z")
      .line("property uint16 label");
  ply.value("int", -100000)
      .value("short", -300)
      .value("char", -5)
      .value("ushort", 65535)
      .end_record();
  ply.value("int", 7).value("short", 32767).value("char", 127).value("ushort", 1).end_record();
  write_file(dir_ / "i.ply", ply.bytes());
  const PointCloud cloud = read_points(dir_ / "i.ply");
  EXPECT_EQ(cloud.positions, (Points{Vec3{-100000, -300, -5}, Vec3{7, 32767, 127}}));
}

/// A Stanford range scan layout: a list element before 'vertex', x y z among other properties,
/// a face element after.
TEST_P(PlyFormats, FindsXyzAmongOtherPropertiesAndSkipsOtherElements) {
  PlyBuilder ply(GetParam());
  ply.line("comment like a Stanford scan")
      .line("obj_info num_cols 2")
      .line("element range_grid 4")
      .line("property list uchar int vertex_indices")
      .line("element vertex 2")
      .line("property float intensity")
      .line("property float x")
      .line("property float y")
      .line("property float z")
      .line("property float nx")
      .line("property float ny")
      .line("property float nz")
      .line("property uchar red")
      .line("property uchar green")
      .line("property uchar blue")
      .line("element face 1")
      .line("property list uchar int vertex_indices");
  ply.value("uchar", 1).value("int", 0).end_record();
  ply.value("uchar", 0).end_record();
  ply.value("uchar", 0).end_record();
  ply.value("uchar", 1).value("int", 1).end_record();
  const std::vector<std::array<double, 10>> vertices{
      {0.25, 1.5, -2.5, 3.75, 0, 0, 1, 255, 128, 0},
      {0.75, -0.5, 8, 1024, 1, 0, 0, 1, 2, 3},
  };
  for (const auto& v : vertices) {
    for (std::size_t i = 0; i < v.size(); ++i) ply.value(i < 7 ? "float" : "uchar", v[i]);
    ply.end_record();
  }
  ply.value("uchar", 3).value("int", 0).value("int", 1).value("int", 0).end_record();
  write_file(dir_ / "scan.ply", ply.bytes());

  const PointCloud cloud = read_points(dir_ / "scan.ply");
  EXPECT_EQ(cloud.positions, (Points{Vec3{1.5, -2.5, 3.75}, Vec3{-0.5, 8, 1024}}));
  EXPECT_EQ(cloud.input_index, (Indices{0, 1}));
}

TEST_P(PlyFormats, DropsNonFinitePointsAndKeepsFileIndices) {
  const std::vector<Vec3> points{{1, 2, 3}, {kNaN, 0, 0}, {4, 5, 6}, {7, 8, 9}, {0, -kInf, 0}};
  write_file(dir_ / "nan.ply", xyz_float_ply(GetParam(), points).bytes());
  const PointCloud cloud = read_points(dir_ / "nan.ply");
  EXPECT_EQ(cloud.positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}, Vec3{7, 8, 9}}));
  EXPECT_EQ(cloud.input_index, (Indices{0, 2, 3}));
  EXPECT_EQ(cloud.points_in_file, 5u);
  EXPECT_EQ(cloud.dropped_nonfinite, 2u);
}

TEST_P(PlyFormats, TruncatedVertexDataNamesFileAndVertex) {
  std::vector<Vec3> points(10, Vec3{1, 2, 3});
  std::string bytes = xyz_float_ply(GetParam(), points).bytes();
  const std::size_t data = bytes.find("end_header\n") + 11;
  const std::size_t per_vertex = (bytes.size() - data) / 10;
  bytes.resize(data + 5 * per_vertex + 2);  // five whole vertices and part of the sixth
  write_file(dir_ / "cut.ply", bytes);
  const std::string message = error_message([&] { read_points(dir_ / "cut.ply"); });
  EXPECT_TRUE(test::io::contains(message, "cut.ply"));
  EXPECT_TRUE(
      test::io::contains(message, "truncated: expected 10 vertices, file ends in vertex 5"));
  if (GetParam() != "ascii") {
    EXPECT_TRUE(test::io::contains(message, "at byte offset " + std::to_string(bytes.size())));
  }
}

TEST_P(PlyFormats, TruncatedElementBeforeVertexIsReported) {
  PlyBuilder ply(GetParam());
  ply.line("element range_grid 3").line("property list uchar int vertex_indices");
  ply.line("element vertex 1")
      .line("property float x")
      .line("property float y")
      .line("property float z");
  ply.value("uchar", 1).value("int", 0).end_record();
  ply.value("uchar", 1);  // the file ends inside the second range_grid record
  write_file(dir_ / "grid.ply", ply.bytes());
  const std::string message = error_message([&] { read_points(dir_ / "grid.ply"); });
  EXPECT_TRUE(test::io::contains(message, "truncated: expected 3 'range_grid' elements"));
  EXPECT_TRUE(test::io::contains(message, "'range_grid' element 1"));
}

class PlyErrors : public ::testing::Test {
 protected:
  std::string message_for(const std::string& bytes) {
    write_file(dir_ / "bad.ply", bytes);
    return error_message([&] { read_points(dir_ / "bad.ply"); });
  }
  TempDir dir_{"io"};
};

TEST_F(PlyErrors, MissingMagic) {
  const std::string message = message_for("PLY\nformat ascii 1.0\nend_header\n");
  EXPECT_TRUE(test::io::contains(message, "bad.ply"));
  EXPECT_TRUE(test::io::contains(message, "missing ply magic"));
}

TEST_F(PlyErrors, MalformedHeaderNamesTheLine) {
  const std::string message = message_for(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty flot x\nend_header\n");
  EXPECT_TRUE(test::io::contains(message, "malformed header at line 4"));
  EXPECT_TRUE(test::io::contains(message, "'flot'"));
  EXPECT_TRUE(test::io::contains(
      message_for("ply\nformat ascii 1.0\nelement vertex many\nend_header\n"), "line 3"));
  EXPECT_TRUE(
      test::io::contains(message_for("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
                         "property before any element"));
  EXPECT_TRUE(test::io::contains(message_for("ply\nformat text 1.0\nend_header\n"),
                                 "unknown format 'text'"));
  EXPECT_TRUE(test::io::contains(message_for("ply\nformat ascii 1.0\nelement vertex 0\n"),
                                 "no end_header"));
}

TEST_F(PlyErrors, NoVertexElementOrNoCoordinate) {
  EXPECT_TRUE(test::io::contains(message_for("ply\nformat ascii 1.0\nelement face 0\nend_header\n"),
                                 "no 'vertex' element"));
  EXPECT_TRUE(
      test::io::contains(message_for("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                     "property float y\nend_header\n"),
                         "no scalar property 'z'"));
}

TEST_F(PlyErrors, AsciiBadNumberNamesTheLine) {
  PlyBuilder ply("ascii");
  ply.line("element vertex 3")
      .line("property float x")
      .line("property float y")
      .line("property float z");
  std::string bytes = ply.bytes() + "1 2 3\n4 five 6\n7 8 9\n";
  const std::string message = message_for(bytes);
  EXPECT_TRUE(test::io::contains(message, "line " + std::to_string(ply.header_lines() + 2)));
  EXPECT_TRUE(test::io::contains(message, "'five'"));
}

/// An ASCII PLY of `lines` vertex lines under a header declaring x y z for each of them.
PlyBuilder ascii_xyz_header(std::size_t vertices) {
  PlyBuilder ply("ascii");
  ply.line("element vertex " + std::to_string(vertices))
      .line("property float x")
      .line("property float y")
      .line("property float z");
  return ply;
}

TEST_F(PlyErrors, AsciiExtraOrMissingValueNamesItsOwnLine) {
  const PlyBuilder ply = ascii_xyz_header(4);
  struct Case {
    std::string body;
    std::size_t line;  // of the body
    std::string count;
  };
  for (const Case& c : {Case{"1 2 3\n4 5 6 7\n8 9 10\n11 12 13\n", 2, "4 values"},
                        Case{"1 2 3\n4 5 6\n8 9\n11 12 13\n", 3, "2 values"}}) {
    const std::string message = message_for(ply.bytes() + c.body);
    EXPECT_TRUE(test::io::contains(message, "bad.ply"));
    EXPECT_TRUE(test::io::contains(message, "line " + std::to_string(ply.header_lines() + c.line) + ": " +
                                                c.count + ", the header declares 3 properties per vertex"));
  }
}

TEST_F(PlyErrors, AsciiListCountSaysHowManyValuesTheLineHolds) {
  PlyBuilder ply("ascii");
  ply.line("element range_grid 2").line("property list uchar int vertex_indices");
  const PlyBuilder vertices = ascii_xyz_header(2);
  const std::string header = ply.bytes();
  const std::string lists = header.substr(0, header.find("end_header")) +
                            vertices.bytes().substr(vertices.bytes().find("element vertex"));
  const std::size_t header_lines = ply.header_lines() + 4;
  // Well formed: lists of 2 and 0 items, then the two vertices.
  write_file(dir_ / "good.ply", lists + "2 5 6\n0\n1 2 3\n4 5 6\n");
  EXPECT_EQ(read_points(dir_ / "good.ply").positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}}));
  // The second list says 1 item and holds 2: the error names that line, not a vertex line.
  const std::string message = message_for(lists + "2 5 6\n1 7 8\n1 2 3\n4 5 6\n");
  EXPECT_TRUE(test::io::contains(message, "line " + std::to_string(header_lines + 2) + ": 3 values"));
  EXPECT_TRUE(test::io::contains(message, "'range_grid' element take 2 here"));
}

TEST_F(PlyErrors, AsciiBlankLinesBetweenRecordsAreSkipped) {
  const PlyBuilder ply = ascii_xyz_header(2);
  write_file(dir_ / "blank.ply", ply.bytes() + "1 2 3\n\n  \r\n4 5 6\n\n");
  EXPECT_EQ(read_points(dir_ / "blank.ply").positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}}));
}

TEST_F(PlyErrors, FaceIndexListLengthMustBeSane) {
  PlyBuilder ply("binary_little_endian");
  ply.line("element range_grid 1").line("property list char int vertex_indices");
  ply.line("element vertex 0")
      .line("property float x")
      .line("property float y")
      .line("property float z");
  ply.value("char", -1);
  EXPECT_TRUE(test::io::contains(message_for(ply.bytes()), "bad list length"));
}

class TextReader : public ::testing::Test {
 protected:
  PointCloud read(const std::string& name, const std::string& text) {
    write_file(dir_ / name, text);
    return read_points(dir_ / name);
  }
  std::string message_for(const std::string& name, const std::string& text) {
    write_file(dir_ / name, text);
    return error_message([&] { read_points(dir_ / name); });
  }
  TempDir dir_{"io"};
};

TEST_F(TextReader, SeparatorsExtraColumnsCommentsAndBlankLines) {
  const PointCloud cloud = read("mixed.xyz",
                                "# a comment\r\n"
                                "// CloudCompare style header\n"
                                "1 2 3\n"
                                "4,5,6,7,8\n"
                                "\n"
                                "   \t \n"
                                "\t7\t8\t9\t255 255 255 label\n"
                                "10;11;12\r\n"
                                "  1.5e3 , -2.5 , +3  \n"
                                "-0.125 0.25 1e-3");  // no final newline
  EXPECT_EQ(cloud.positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}, Vec3{7, 8, 9}, Vec3{10, 11, 12},
                                     Vec3{1500, -2.5, 3}, Vec3{-0.125, 0.25, 1e-3}}));
  EXPECT_EQ(cloud.input_index, (Indices{0, 1, 2, 3, 4, 5}));
}

TEST_F(TextReader, DecimalCommasAreAnErrorNamingTheLineNotThreeOtherNumbers) {
  // issue 36: "94,886 91,554 98,416" was read as (94, 886, 91)
  write_file(dir_ / "comma.xyz", "94,886 91,554 98,416\n");
  const std::string msg = error_message([&] { read_points(dir_ / "comma.xyz"); });
  EXPECT_TRUE(test::io::contains(msg, "comma.xyz: line 1: '94,886 91,554 98,416' has decimal commas"))
      << msg;
  EXPECT_TRUE(test::io::contains(msg, "crust reads '.' as the decimal point")) << msg;
  EXPECT_EQ(read("untidy.xyz", "1 2,3 4\n1.5 2.5,3.5\n").positions, (Points{Vec3{1, 2, 3}, Vec3{1.5, 2.5, 3.5}}));
  EXPECT_TRUE(test::io::contains(message_for("later.xyz", "1 2 3\n4,5 6,25 7,125\n"), "later.xyz: line 2:"));
}

TEST_F(TextReader, CsvTxtAndUpperCaseExtensions) {
  EXPECT_EQ(read("a.csv", "1,2,3\n4,5,6\n").positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}}));
  EXPECT_EQ(read("b.txt", "1 2 3\n").positions, (Points{Vec3{1, 2, 3}}));
  EXPECT_EQ(read("C.XYZ", "1 2 3\n").positions, (Points{Vec3{1, 2, 3}}));
}

TEST_F(TextReader, ParsesExactDoubles) {
  const PointCloud cloud =
      read("precise.xyz", "637177.98 849393.95 411.19\n0.1 -1e-300 123456789.123456789\n");
  EXPECT_EQ(cloud.positions,
            (Points{Vec3{637177.98, 849393.95, 411.19}, Vec3{0.1, -1e-300, 123456789.123456789}}));
}

TEST_F(TextReader, BadLinesNameTheLineNumber) {
  std::string message = message_for("short.xyz", "# header\n1 2 3\n\n1 2\n");
  EXPECT_TRUE(test::io::contains(message, "short.xyz"));
  EXPECT_TRUE(test::io::contains(message, "line 4"));
  message = message_for("word.csv", "1,2,3\n1,x,3\n");
  EXPECT_TRUE(test::io::contains(message, "line 2"));
  EXPECT_TRUE(test::io::contains(message, "'x'"));
  EXPECT_TRUE(test::io::contains(message_for("junk.txt", "1 2 3abc\n"), "line 1"));
}

TEST_F(TextReader, NanAndInfAreDroppedAndCounted) {
  const PointCloud cloud =
      read("nan.xyz", "0 0 0\nnan 1 1\n2 2 2\n3 3 3\n4 inf 4\n-inf 5 5\n6 6 -nan\n");
  EXPECT_EQ(cloud.positions, (Points{Vec3{0, 0, 0}, Vec3{2, 2, 2}, Vec3{3, 3, 3}}));
  EXPECT_EQ(cloud.input_index, (Indices{0, 2, 3}));
  EXPECT_EQ(cloud.points_in_file, 7u);
  EXPECT_EQ(cloud.dropped_nonfinite, 4u);
}

TEST_F(TextReader, PtsCountLineIsSkipped) {
  const PointCloud cloud = read("scan.pts", "2\n1 2 3 -1024 10 20 30\n4 5 6 -900 10 20 30\n");
  EXPECT_EQ(cloud.positions, (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}}));
  EXPECT_EQ(cloud.points_in_file, 2u);
  // Only .pts files have a count line; elsewhere a lone number is an error.
  EXPECT_TRUE(test::io::contains(message_for("count.xyz", "2\n1 2 3\n4 5 6\n"), "line 1"));
}

TEST_F(TextReader, PtsHoppeRecords) {
  const PointCloud cloud = read(
      "cactus.pts", "# Created by ioa3d\nd 1 1 1\ns 1 1 1\ng 1 0 0\np 0.5 0.25 0.125\np 1 2 3\n");
  EXPECT_EQ(cloud.positions, (Points{Vec3{0.5, 0.25, 0.125}, Vec3{1, 2, 3}}));
  EXPECT_TRUE(test::io::contains(message_for("tag.pts", "q 1 2 3\n"), "line 1"));
}

TEST_F(TextReader, OnlyCommentsGiveAnEmptyCloud) {
  const PointCloud cloud = read("none.xyz", "# nothing here\n\n");
  EXPECT_TRUE(cloud.positions.empty());
  EXPECT_EQ(cloud.points_in_file, 0u);
}

TEST_F(TextReader, OffVerticesWithHeaderVariantsAndComments) {
  const std::string off =
      "OFF\n# a comment\n\n4 2 0\n0 0 0\n1 0 0 # trailing comment\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 "
      "3\n";
  const PointCloud cloud = read("m.off", off);
  EXPECT_EQ(cloud.positions, (Points{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}));
  EXPECT_EQ(cloud.input_index, (Indices{0, 1, 2, 3}));

  EXPECT_EQ(read("n.off", "NOFF\n2 0 0\n1 2 3 0 0 1\n4 5 6 1 0 0\n").positions,
            (Points{Vec3{1, 2, 3}, Vec3{4, 5, 6}}));
  EXPECT_EQ(read("c.off", "COFF 1 0 0\n1.5 2.5 3.5 255 0 0 255\n").positions,
            (Points{Vec3{1.5, 2.5, 3.5}}));
  EXPECT_EQ(read("h.off", "1 0 0\n7 8 9\n").positions, (Points{Vec3{7, 8, 9}}));
}

TEST_F(TextReader, OffErrors) {
  EXPECT_TRUE(test::io::contains(message_for("t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"),
                                 "truncated: expected 3 vertices, file ends in vertex 2"));
  EXPECT_TRUE(test::io::contains(message_for("b.off", "OFF\n2 0 0\n0 0 0\n1 zero 0\n"), "line 4"));
  EXPECT_TRUE(test::io::contains(message_for("v.off", "4OFF\n1 0 0\n0 0 0 0\n"),
                                 "unsupported OFF variant"));
  EXPECT_TRUE(test::io::contains(message_for("bin.off", "OFF BINARY\n"), "binary OFF"));
}

class ReadPointsErrors : public ::testing::Test {
 protected:
  TempDir dir_{"io"};
};

TEST_F(ReadPointsErrors, EmptyFile) {
  write_file(dir_ / "empty.ply", "");
  const std::string message = error_message([&] { read_points(dir_ / "empty.ply"); });
  EXPECT_TRUE(test::io::contains(message, "empty.ply"));
  EXPECT_TRUE(test::io::contains(message, "file is empty"));
}

TEST_F(ReadPointsErrors, MissingFile) {
  const std::string message = error_message([&] { read_points(dir_ / "absent.xyz"); });
  EXPECT_TRUE(test::io::contains(message, "absent.xyz"));
  EXPECT_TRUE(test::io::contains(message, "cannot open"));
}

TEST_F(ReadPointsErrors, UnknownExtensionListsSupportedOnes) {
  write_file(dir_ / "points.abc", "1 2 3\n");
  const std::string message = error_message([&] { read_points(dir_ / "points.abc"); });
  EXPECT_TRUE(test::io::contains(message, "points.abc"));
  EXPECT_TRUE(test::io::contains(message, "'.abc'"));
  EXPECT_TRUE(test::io::contains(message, ".ply, .xyz, .pts, .txt, .csv, .off"));
  write_file(dir_ / "noext", "1 2 3\n");
  EXPECT_TRUE(
      test::io::contains(error_message([&] { read_points(dir_ / "noext"); }), "no file extension"));
}

/// Files of the CGAL demo archive (skipped when the archive is not installed).
TEST(RealFiles, CgalDemoPointSets) {
  const std::vector<std::pair<std::string, std::size_t>> cases{
      {"data/meshes/bunny00.off", 37706},
      {"data/points_3/kitten.xyz", 5210},
      {"data/points_3/b9_training.ply", 22300},  // binary little endian
      {"data/points_3/hippo1.ply", 6104},
  };
  for (const auto& [file, points] : cases) {
    const auto path = test::cgal_data_file(file);
    if (!path) GTEST_SKIP() << file << " is not available";
    const PointCloud cloud = read_points(*path);
    EXPECT_EQ(cloud.positions.size(), points) << file;
    EXPECT_EQ(cloud.dropped_nonfinite, 0u) << file;
  }
}

}  // namespace
}  // namespace crust
