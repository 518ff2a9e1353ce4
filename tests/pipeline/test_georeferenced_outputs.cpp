// A georeferenced scan keeps its precision in every output format and on every path (issue
// 36): a 20 m sphere at UTM-like coordinates (512345, 5412345, 250), reconstructed in memory,
// decimated and replayed, and streamed into tiles. Each output's vertices are compared with
// the .ply of the same run, which holds the input's exact doubles: a .drc and tiles within
// half their quantization step per coordinate, .obj and .off to the last bit (shortest
// round-trip digits). (Before issue 36's fix the .drc was 0.24 m off: float32 steps of 0.5 m.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const Vec3 kFar{512345, 5412345, 250};

std::vector<Vec3> absolute(const Mesh& mesh) {
  std::vector<Vec3> points;
  for (const Vec3& v : mesh.vertices) points.push_back(mesh.origin + v);
  return points;
}

/// The largest per-coordinate difference between a vertex of `mesh` and the nearest vertex of
/// `exact` (brute force: a few thousand vertices).
double worst_coordinate_error(const std::vector<Vec3>& exact, const std::vector<Vec3>& mesh) {
  double worst = 0;
  for (const Vec3& p : mesh) {
    double best = std::numeric_limits<double>::infinity(), best_coord = 0;
    for (const Vec3& q : exact) {
      const Vec3 d = p - q;
      const double d2 = d.x * d.x + d.y * d.y + d.z * d.z;
      if (d2 < best) {
        best = d2;
        best_coord = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
      }
    }
    worst = std::max(worst, best_coord);
  }
  return worst;
}

struct FarScan {
  test::TempDir dir{"georef"};
  fs::path input = dir / "far.xyz";
  FarScan() { test::write_xyz(input, test::sphere_uniform(3000, 20.0, kFar, 17)); }

  /// Runs one reconstruction into `ply` and `other` with the same settings.
  std::vector<Vec3> run(const std::string& other, std::vector<std::string> sets) const {
    for (const std::string& out : {std::string("exact.ply"), other}) {
      std::vector<std::string> args = {"reconstruct", input.string(), (dir / out).string()};
      for (const auto& s : sets) args.insert(args.end(), {"--set", s});
      const auto r = run_cli(args);
      EXPECT_EQ(r.status, 0) << out << ": " << r.err;
    }
    return absolute(read_mesh(dir / "exact.ply"));
  }
};

void expect_within_half_a_step(const fs::path& output, const std::vector<Vec3>& exact) {
  const Mesh mesh = read_mesh(output);
  ASSERT_FALSE(mesh.vertices.empty()) << output;
  const double step = mesh_position_step(output);
  ASSERT_GT(step, 0) << output;
  const double worst = worst_coordinate_error(exact, absolute(mesh));
  // Half a step, and the float32 rounding of a position relative to the centre (a .drc's
  // dequantized value is a float; 2 ulps at the sphere's 20 m radius, 4e-6 m).
  const double ulp = std::nextafter(32.0f, 64.0f) - 32.0f;
  EXPECT_LE(worst, 0.5 * step + 2 * ulp) << output << ": a vertex " << worst << " off, the step is " << step;
  EXPECT_LT(worst, 0.01) << output << ": off by more than a centimetre";
}

TEST(Georeferenced, ADracoInMemoryKeepsHalfItsQuantizationStep) {
  const FarScan scan;
  const std::vector<Vec3> exact = scan.run("far.drc", {});
  ASSERT_GT(exact.size(), 2900u);
  EXPECT_LT(worst_coordinate_error(test::sphere_uniform(3000, 20.0, kFar, 17), exact), 1e-9)
      << "the .ply holds the input's own doubles";
  expect_within_half_a_step(scan.dir / "far.drc", exact);
}

TEST(Georeferenced, ADracoDecimatedAndReplayedKeepsHalfItsQuantizationStep) {
  const FarScan scan;
  const std::vector<Vec3> exact = scan.run("far.drc", {"decimate.target_points=1000", "decimate.stream_replay=off"});
  expect_within_half_a_step(scan.dir / "far.drc", exact);
}

TEST(Georeferenced, StreamedTilesKeepHalfTheirQuantizationStep) {
  const FarScan scan;
  const std::vector<Vec3> exact =
      scan.run("far.drc", {"decimate.target_points=1000", "decimate.stream_replay=on", "output.tiles=true"});
  ASSERT_TRUE(fs::exists(scan.dir / "far" / "tileset.json"));
  expect_within_half_a_step(scan.dir / "far", exact);
}

TEST(Georeferenced, ObjAndOffKeepEveryBit) {
  const FarScan scan;
  const std::vector<Vec3> exact = scan.run("far.obj", {});
  EXPECT_EQ(worst_coordinate_error(exact, absolute(read_mesh(scan.dir / "far.obj"))), 0.0);
  const std::vector<Vec3> again = scan.run("far.off", {});
  EXPECT_EQ(worst_coordinate_error(again, absolute(read_mesh(scan.dir / "far.off"))), 0.0);
}

}  // namespace
}  // namespace crust
