// Malformed PLY files given to the real binary (issue 13): exit 1, one error line that names
// the file and the line (ASCII) or the element and byte offset (binary), nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "crust/io/mesh_io.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

using test::expect_bad_input;
using test::Strings;

/// The header of an ASCII PLY declaring `vertices` x y z vertices.
std::string ascii_header(std::size_t vertices) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

std::size_t line_count(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

/// The "x y z" lines of n points on the unit sphere.
Strings sphere_lines(std::size_t n) {
  Strings lines;
  for (const Vec3& p : test::sphere_uniform(n)) {
    lines.push_back(std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z));
  }
  return lines;
}

std::string ascii_ply(std::size_t declared, const Strings& lines) {
  std::string text = ascii_header(declared);
  for (const auto& l : lines) text += l + "\n";
  return text;
}

constexpr std::size_t kPoints = 500;
constexpr std::size_t kBad = 200;  // the vertex whose line is malformed

/// "line N" of vertex kBad in a file with ascii_header(kPoints).
std::string bad_line() { return "line " + std::to_string(line_count(ascii_header(kPoints)) + kBad + 1); }

TEST(MalformedPly, AsciiExtraTokenNamesItsLineInsteadOfShiftingEveryLaterVertex) {
  Strings lines = sphere_lines(kPoints);
  lines[kBad] += " 0.5";
  expect_bad_input("extra.ply", ascii_ply(kPoints, lines),
                   {bad_line() + ": 4 values, the header declares 3 properties per vertex"});
}

TEST(MalformedPly, AsciiMissingTokenNamesItsOwnLine) {
  Strings lines = sphere_lines(kPoints);
  lines[kBad] = "0.1 0.2";
  expect_bad_input("missing.ply", ascii_ply(kPoints, lines),
                   {bad_line() + ": 2 values, the header declares 3 properties per vertex"});
}

TEST(MalformedPly, AsciiNonNumberNamesTheLineAndTheToken) {
  Strings lines = sphere_lines(kPoints);
  lines[kBad] = "0.1 zero 0.3";
  expect_bad_input("word.ply", ascii_ply(kPoints, lines), {bad_line() + ": bad number 'zero'"});
}

TEST(MalformedPly, AsciiTruncatedNamesTheVertexWhereTheFileEnds) {
  const Strings lines = sphere_lines(kBad);
  expect_bad_input("short.ply", ascii_ply(kPoints, lines),
                   {"truncated: expected " + std::to_string(kPoints) + " vertices, file ends in vertex " +
                    std::to_string(kBad)});
}

TEST(MalformedPly, AsciiLinesBeyondTheDeclaredCountAreIgnoredWithAWarning) {
  const test::Sandbox box;
  test::write_text(box.in / "more.ply", ascii_ply(kBad, sphere_lines(kPoints)));
  const auto r = test::run_cli({"reconstruct", box.input("more.ply"), box.output("mesh.ply")});
  ASSERT_EQ(r.status, 0) << r.err;
  const Strings warnings = test::warning_lines(r.err);
  ASSERT_EQ(warnings.size(), 1u) << r.err;
  const std::string last = "line " + std::to_string(line_count(ascii_header(kBad)) + kBad);
  for (const std::string& part : {std::string("more.ply"), "lines after " + last + " are ignored",
                                  "declares " + std::to_string(kBad) + " vertices"})
    EXPECT_TRUE(test::has(warnings[0], part)) << part << " missing: " << warnings[0];
  EXPECT_EQ(read_mesh(box.out / "mesh.ply").vertices.size(), kBad);
}

/// A binary PLY of points (crust's own writer): the header, then 3 doubles per vertex.
std::string binary_ply(std::size_t points) {
  const test::TempDir dir("malformed-ply");
  Mesh mesh;
  mesh.vertices = test::sphere_uniform(points);
  write_mesh(dir / "points.ply", mesh);
  return test::read_text(dir / "points.ply");
}

TEST(MalformedPly, BinaryTruncatedNamesTheVertexAndTheByteOffset) {
  std::string bytes = binary_ply(kPoints);
  const std::size_t data = bytes.find("end_header\n") + std::string("end_header\n").size();
  const std::size_t record = (bytes.size() - data) / kPoints;
  bytes.resize(data + kBad * record + record / 2);
  expect_bad_input("cut.ply", bytes,
                   {"truncated: expected " + std::to_string(kPoints) + " vertices, file ends in vertex " +
                        std::to_string(kBad),
                    "at byte offset " + std::to_string(bytes.size())});
}

TEST(MalformedPly, BinaryHeaderCountingMoreVerticesThanTheDataHold) {
  std::string bytes = binary_ply(kPoints);
  const std::string declared = "element vertex " + std::to_string(kPoints) + "\n";
  const std::string lie = "element vertex " + std::to_string(2 * kPoints) + "\n";
  bytes.replace(bytes.find(declared), declared.size(), lie);
  expect_bad_input("lies.ply", bytes,
                   {"truncated: expected " + std::to_string(2 * kPoints) + " vertices, file ends in vertex " +
                    std::to_string(kPoints)});
}

/// Runs `reconstruct in/NAME out/mesh.ply` on `bytes`, which must succeed; its warning lines.
Strings warnings_of_success(const std::string& name, const std::string& bytes) {
  const test::Sandbox box;
  test::write_text(box.in / name, bytes);
  const auto r = test::run_cli({"reconstruct", box.input(name), box.output("mesh.ply")});
  EXPECT_EQ(r.status, 0) << r.err;
  return test::warning_lines(r.err);
}

TEST(MalformedPly, BinaryHeaderCountingFewerVerticesThanTheDataHoldWarns) {
  std::string bytes = binary_ply(kPoints);
  EXPECT_EQ(warnings_of_success("exact.ply", bytes), Strings{}) << "a well-formed file reads without warnings";
  const std::string declared = "element vertex " + std::to_string(kPoints) + "\n";
  const std::string lie = "element vertex " + std::to_string(kBad) + "\n";
  bytes.replace(bytes.find(declared), declared.size(), lie);
  const Strings warnings = warnings_of_success("fewer.ply", bytes);
  ASSERT_EQ(warnings.size(), 1u);
  for (const std::string& part : {std::string("fewer.ply: the bytes after byte offset "),
                                  "are ignored: the header declares " + std::to_string(kBad) + " vertices"})
    EXPECT_TRUE(test::has(warnings[0], part)) << part << " missing: " << warnings[0];
}

TEST(MalformedPly, AsciiLinesBeyondTheDeclaredCountWarnAlsoBeforeAnEmptyFaceElement) {
  std::string text = ascii_ply(kBad, sphere_lines(kPoints));
  text.replace(text.find("end_header"), 0, "element face 0\nproperty list uchar int vertex_indices\n");
  const Strings warnings = warnings_of_success("faces.ply", text);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(test::has(warnings[0], "declares " + std::to_string(kBad) + " vertices")) << warnings[0];
}

}  // namespace
}  // namespace crust
