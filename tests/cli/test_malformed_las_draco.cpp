// Malformed LAS and Draco files given to the real binary (issue 13): exit 1, one error line
// naming the file and the header field (LAS) or Draco's complaint, nothing written.
#include <gtest/gtest.h>

#include <string>

#include "support/cli_checks.hpp"
#include "support/las_file.hpp"

namespace crust {
namespace {

using test::expect_bad_input;
using test::LasSpec;

/// Records spread over a few metres: valid points for a reconstruction once read.
std::vector<test::LasRecord> some_records() {
  std::vector<test::LasRecord> records;
  for (std::int32_t i = 0; i < 50; ++i) records.push_back({i * 37 % 1000, i * 53 % 1000, i * i % 1000});
  return records;
}

TEST(MalformedLas, VersionOutsideTheSupportedOnesNamesTheField) {
  expect_bad_input("v2.las", test::las_bytes(LasSpec{.major = 2, .minor = 0, .records = some_records()}),
                   {"field 'version' (2.0)", "1.0-1.4"});
}

TEST(MalformedLas, PointDataOffsetInsideTheHeaderNamesTheField) {
  expect_bad_input("offset.las", test::las_bytes(LasSpec{.records = some_records(), .point_offset = 120}),
                   {"field 'offset to point data' (120)", "inside the 227-byte public header"});
}

TEST(MalformedLas, ZeroScaleNamesTheFieldInsteadOfBlamingTooFewPoints) {
  expect_bad_input("scale.las", test::las_bytes(LasSpec{.records = some_records(), .scale = {0.01, 0.01, 0}}),
                   {"field 'Z scale factor' (0)", "finite non-zero"});
}

TEST(MalformedLas, TruncatedPointDataSaysHowManyPointsTheFileHolds) {
  std::string bytes = test::las_bytes(LasSpec{.records = some_records()});
  bytes.resize(bytes.size() - 30);
  expect_bad_input("cut.las", bytes, {"truncated: header announces 50 points, file holds 48"});
  expect_bad_input("header.las", bytes.substr(0, 100), {"truncated", "public header"});
}

TEST(MalformedDraco, GarbageBytesAreNotADracoMesh) {
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919 + 13) & 0xff);
  expect_bad_input("garbage.drc", garbage, {"not a Draco mesh"});
  expect_bad_input("text.drc", "DRACO but not really\n", {"not a Draco mesh"});
}

}  // namespace
}  // namespace crust
