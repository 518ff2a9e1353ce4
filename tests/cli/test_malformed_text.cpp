// Malformed text point files and meshes (XYZ, CSV, OFF, OBJ) given to the real binary
// (issue 13): exit 1, one error line naming the file and the line, nothing written; an OFF
// whose counts line declares fewer vertices than it holds is read with a warning.
#include <gtest/gtest.h>

#include <string>

#include "crust/io/mesh_io.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

using test::expect_bad_input;
using test::Strings;

/// "x<sep>y<sep>z" lines of n points on the unit sphere, each ended by a newline.
std::string sphere_text(std::size_t n, const std::string& sep = " ") {
  std::string text;
  for (const Vec3& p : test::sphere_uniform(n))
    text += std::to_string(p.x) + sep + std::to_string(p.y) + sep + std::to_string(p.z) + "\n";
  return text;
}

TEST(MalformedText, XyzBadLineNamesTheLineAndTheToken) {
  expect_bad_input("word.xyz", sphere_text(3) + "0 0 zero\n" + sphere_text(20), {"line 4", "'zero' is not a number"});
}

TEST(MalformedText, CsvLineWithAMissingColumnNamesTheLine) {
  expect_bad_input("short.csv", sphere_text(5, ",") + "1,2\n" + sphere_text(20, ","),
                   {"line 6", "expected three numbers (x y z), found only 2"});
}

TEST(MalformedText, PointsBeyondFloatRangeOfTheCentreAreNamedAsSuch) {
  // With 1e300 in the box, its centre is near 5e299: every point is too far from it.
  const std::string sphere = sphere_text(500);
  expect_bad_input("far.xyz", sphere + "1e300 0 0\n",
                   {"501 of 501 points", "exceed the float32 range", "relative to the bounding-box centre",
                    "the first is point 0", "is point 500's"});
}

TEST(MalformedOff, BadCountsNameTheLine) {
  expect_bad_input("counts.off", "OFF\nthree 0 0\n" + sphere_text(3), {"line 2", "bad vertex count 'three'"});
  expect_bad_input("nofaces.off", "OFF\n3\n" + sphere_text(3), {"line 2", "missing face count"});
}

TEST(MalformedOff, ShortVertexListNamesTheVertexWhereTheFileEnds) {
  expect_bad_input("short.off", "OFF\n500 0 0\n" + sphere_text(300),
                   {"truncated: expected 500 vertices, file ends in vertex 300"});
}

TEST(MalformedOff, MoreVertexLinesThanTheCountsLineDeclaresWarnWithBothNumbers) {
  const test::Sandbox box;
  test::write_text(box.in / "more.off", "OFF\n400 0 0\n" + sphere_text(500));
  const auto r = test::run_cli({"reconstruct", box.input("more.off"), box.output("mesh.ply")});
  ASSERT_EQ(r.status, 0) << r.err;
  const Strings warnings = test::warning_lines(r.err);
  ASSERT_EQ(warnings.size(), 1u) << r.err;
  for (const char* part : {"more.off", "declares 400 vertices", "500 vertex lines"})
    EXPECT_TRUE(test::has(warnings[0], part)) << part << " missing: " << warnings[0];
  EXPECT_EQ(read_mesh(box.out / "mesh.ply").vertices.size(), 400u);
}

TEST(MalformedOff, FaceLinesAfterTheVerticesAreNoVertexLines) {
  const test::Sandbox box;
  test::write_text(box.in / "faces.off", "OFF\n500 2 0\n" + sphere_text(500) + "3 0 1 2\n3 0 2 3\n");
  const auto r = test::run_cli({"reconstruct", box.input("faces.off"), box.output("mesh.ply")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::warning_lines(r.err), Strings{});
}

TEST(MalformedObj, VertexLineWithTwoNumbersNamesTheLine) {
  std::string obj;
  for (const Vec3& p : test::sphere_uniform(10))
    obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  expect_bad_input("v.obj", "# a comment\n" + obj + "v 1 2\n", {"line 12", "expected three numbers after 'v', found only 2"});
  expect_bad_input("word.obj", obj + "v 1 two 3\n", {"line 11", "'two' is not a number"});
}

}  // namespace
}  // namespace crust
